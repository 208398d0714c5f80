"""`ros2 ...` as users run it: command-line errors, packages and `ros2 run`, and the graph
commands against tests/cli/probe_node.py running in another process."""

import os
import re
import shutil
import subprocess
import sys

import pytest
from pushlearn_cli.main import main
from ros2_helpers import make_fake_prefix, ros2_until, run_ros2, start_probe


def test_unknown_command_and_verb_list_what_is_supported(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["fly"])
    assert exit_info.value.code != 0
    stderr = capsys.readouterr().err
    assert "invalid choice: 'fly'" in stderr
    assert ("'action', 'bag', 'daemon', 'doctor', 'interface', 'launch', 'node', 'param', "
            "'pkg', 'run', 'service', 'topic'") in stderr
    with pytest.raises(SystemExit) as exit_info:
        main(["topic", "subscribe", "/x"])
    assert exit_info.value.code == 2
    assert ("'bw', 'delay', 'echo', 'find', 'hz', 'info', 'list', 'pub', 'type'"
            in capsys.readouterr().err)
    assert main(["topic"]) == 2  # a command without a verb prints its verbs


@pytest.mark.parametrize("argv, fragment", [
    (("topic", "pub", "--once", "/x", "std_msgs/msg/Nope", "{}"), "has no msg 'Nope'"),
    (("topic", "echo", "/x", "nopkg/Thing"), "no interface package 'nopkg'"),
    (("service", "call", "/x", "std_srvs/srv/Trigger", "{a: "), "invalid YAML"),
    (("topic", "pub", "--once", "/x", "std_msgs/String", "{data: [1]}"),
     "field 'data' expects a string"),
    (("action", "send_goal", "/x", "pushlearn_msgs/MoveToTarget", "{nope: 1}"),
     "has no field 'nope'"),
    (("service", "call", "/x", "pushlearn_msgs/msg/WorldState"), "invalid srv type"),
])
def test_bad_type_and_bad_yaml_are_one_line_errors_with_status_1(argv, fragment, capsys):
    assert main(list(argv)) == 1  # ros2cli: a RuntimeError's message, status 1
    stderr = capsys.readouterr().err
    assert stderr.startswith("ros2: error: ") and fragment in stderr
    assert stderr.count("\n") == 1, stderr


def test_ros2_on_path_is_this_command():
    ros2 = shutil.which("ros2")
    assert ros2 is not None
    result = subprocess.run([ros2, "pkg", "prefix", "pushlearn_cli"], capture_output=True,
                            text=True, timeout=30)
    assert result.returncode == 0, result.stderr
    assert os.path.isdir(os.path.join(result.stdout.strip(), "share", "pushlearn_cli"))


def test_pkg_list_and_executables(tmp_path, monkeypatch, capsys):
    prefix = make_fake_prefix(tmp_path)
    monkeypatch.setenv("AMENT_PREFIX_PATH",
                       os.pathsep.join([str(prefix), os.environ["AMENT_PREFIX_PATH"]]))

    def output(*argv):
        assert main(list(argv)) == 0
        return capsys.readouterr().out

    packages = output("pkg", "list").splitlines()
    assert {"cli_probe", "pushlearn_cli", "pushlearn_msgs"} <= set(packages)
    assert packages == sorted(packages)
    assert output("pkg", "executables", "cli_probe") == "cli_probe param_node\n"
    assert output("pkg", "executables", "cli_probe", "--full-path") == \
        f"{prefix}/lib/cli_probe/param_node\n"
    assert "cli_probe param_node\n" in output("pkg", "executables")
    assert output("pkg", "prefix", "cli_probe") == f"{prefix}\n"
    assert main(["pkg", "executables", "no_such_package"]) == 1
    assert capsys.readouterr().err == "ros2: error: Package 'no_such_package' not found\n"


def test_run_forwards_remaps_parameters_and_arguments(ros_domain, tmp_path, monkeypatch):
    prefix = make_fake_prefix(tmp_path)
    monkeypatch.setenv("AMENT_PREFIX_PATH",
                       os.pathsep.join([str(prefix), os.environ["AMENT_PREFIX_PATH"]]))
    result = run_ros2("run", "cli_probe", "param_node", "--verbose", "extra", "--ros-args",
                      "-r", "__node:=renamed", "-r", "out:=/remapped", "-p", "gain:=2.5")
    assert result.returncode == 0, result.stderr
    assert result.stdout == "/renamed /remapped gain=2.5 ['--verbose', 'extra']\n"
    missing = run_ros2("run", "cli_probe", "nothing_here")
    assert missing.returncode == 1
    assert "No executable 'nothing_here' found in package 'cli_probe'" in missing.stderr
    not_executable = run_ros2("run", "cli_probe", "README")
    assert not_executable.returncode == 1


def test_topic_list_info_echo_and_pub(ros_domain, start_process):
    probe = start_probe(start_process)
    listed = ros2_until(lambda r: "/probe/chatter" in r.stdout, "topic", "list", "-t")
    assert "/probe/chatter [std_msgs/msg/String]\n" in listed.stdout, listed
    assert "/probe/inbox [std_msgs/msg/String]\n" in listed.stdout
    nodes = ros2_until(lambda r: "/probe" in r.stdout, "node", "list")
    assert nodes.stdout.splitlines() == ["/probe"], nodes

    verbose = run_ros2("topic", "info", "/probe/chatter", "-v")
    assert verbose.stdout.startswith("Type: std_msgs/msg/String\n\nPublisher count: 1\n\n")
    assert "Node name: probe\nNode namespace: /\n" in verbose.stdout
    assert "Endpoint type: PUBLISHER" in verbose.stdout

    echo = run_ros2("topic", "echo", "/probe/chatter", "--once", "--timeout", "20")
    assert echo.returncode == 0, echo.stderr
    assert echo.stderr == ""  # no "does not appear to be published yet": it is
    assert echo.stdout == "data: 'hello: probe'\n---\n"  # quoted because of ': '
    field = run_ros2("topic", "echo", "/probe/chatter", "std_msgs/msg/String", "--once",
                     "--field", "data", "--qos-reliability", "best_effort", "--timeout", "20")
    assert field.stdout == "hello: probe\n---\n"

    pub = run_ros2("topic", "pub", "--once", "--keep-alive", "0.5", "/probe/inbox",
                   "std_msgs/String", "{data: from the cli}")
    assert pub.returncode == 0, pub.stderr
    assert "publisher: beginning loop\n" in pub.stdout
    assert "publishing #1: std_msgs.msg.String(data='from the cli')\n" in pub.stdout
    assert probe.wait_for_output("inbox: from the cli", timeout=10), probe.output()
    times = run_ros2("topic", "pub", "-t", "3", "-r", "20", "/probe/inbox", "std_msgs/String",
                     "{data: counted}")
    assert times.returncode == 0, times.stderr
    assert [line.split(":")[0] for line in times.stdout.splitlines() if line] == [
        "Waiting for at least 1 matching subscription(s)...", "publisher", "publishing #1",
        "publishing #2", "publishing #3"]
    assert probe.wait_for_output("inbox: counted\n" * 3, timeout=10), probe.output()


def test_hz_and_waiting_echo_stop_cleanly_on_ctrl_c(ros_domain, start_process):
    start_probe(start_process)
    hz = start_process([sys.executable, "-m", "pushlearn_cli", "topic", "hz", "/probe/chatter"],
                       name="hz")
    echo = start_process([sys.executable, "-m", "pushlearn_cli", "topic", "echo", "/absent"],
                         name="echo")
    assert hz.wait_for_output("window:", timeout=30), hz.output()
    assert hz.stop() == 2  # Ctrl-C: ros2cli returns signal.SIGINT
    assert "does not appear to be published yet" not in hz.output()
    match = re.search(r"average rate: (\d+\.\d{3})\n\tmin: \d+\.\d{3}s max: \d+\.\d{3}s "
                      r"std dev: \d+\.\d{5}s window: \d+\n", hz.output())
    assert match, hz.output()
    assert 2.0 < float(match.group(1)) < 50.0  # the probe publishes at 10 Hz
    assert echo.wait_for_output("does not appear to be published yet", timeout=30)
    assert echo.stop() == 2
    for process in (hz, echo):
        assert "Traceback" not in process.output()
    timed_out = run_ros2("topic", "echo", "/absent", "std_msgs/String", "--timeout", "0.5")
    assert timed_out.returncode == 1
    assert "no message on '/absent' within 0.5 s" in timed_out.stderr


def test_service_list_call_and_action_send_goal(ros_domain, start_process):
    probe = start_probe(start_process)
    services = ros2_until(lambda r: "/probe/trigger" in r.stdout, "service", "list", "-t")
    assert "/probe/trigger [std_srvs/srv/Trigger]\n" in services.stdout, services
    call = run_ros2("service", "call", "/probe/trigger", "std_srvs/srv/Trigger",
                    "--timeout", "20")
    assert call.returncode == 0, call.stderr
    assert call.stdout.endswith(  # after "waiting for service..." when discovery is slow
        "requester: making request: std_srvs.srv.Trigger_Request()\n\n"
        "response:\nstd_srvs.srv.Trigger_Response(success=True, message='call 1')\n\n"), call

    goal = run_ros2("action", "send_goal", "/probe/move", "pushlearn_msgs/action/MoveToTarget",
                    "{object: blue, x: 0.5}", "--feedback", "--timeout", "20")
    assert goal.returncode == 0, goal
    out = goal.stdout
    assert out.startswith("Waiting for an action server to become available...\n"
                          "Sending goal:\n     object: blue\nx: 0.5\ny: 0.0\n")
    assert re.search(r"Goal accepted with ID: [0-9a-f]{32}\n", out)
    assert "Feedback:\n    frame: 1\nposition_error: 0.5\n" in out
    assert "Feedback:\n    frame: 2\nposition_error: 0.25\n" in out
    assert "Result:\n    reached: true\nframes: 2\n" in out
    assert "message: reached blue\n" in out
    assert out.endswith("Goal finished with status: SUCCEEDED\n")

    long_goal = start_process([sys.executable, "-m", "pushlearn_cli", "action", "send_goal",
                               "/probe/move", "pushlearn_msgs/MoveToTarget",
                               "{object: blue, max_frames: 100000}", "--feedback"],
                              name="send_goal")
    assert long_goal.wait_for_output("Feedback:", timeout=30), long_goal.output()
    assert long_goal.stop() == 2  # Ctrl-C
    assert "Canceling goal...\n" in long_goal.output()  # feedback may still interleave
    assert long_goal.output().endswith("Goal canceled.\n"), long_goal.output()
    assert probe.wait_for_output("goal canceled after", timeout=10), probe.output()
