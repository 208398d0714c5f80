"""Verbs against one live graph started with `ros2 launch pushlearn_bringup graph.launch.xml
mode:=realtime` (simulator stepping on its own at 100 frames/s, model node), shared by the
module: `param set|dump`, `topic bw|delay`, and tests/cli/ros2cli_script.sh, a script
written for ros2cli, run unchanged."""

import os
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest
import yaml
from conftest import NodeProcess, _acquire_domain, _release_domain
from ros2_helpers import run_ros2

SCRIPT = Path(__file__).with_name("ros2cli_script.sh")
# Longest wait for a periodic verb's reports: process start, discovery of the topic and two
# report periods, on 2 loaded cores.
REPORT_TIMEOUT = 60.0


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    """The launched graph on an exclusive ROS_DOMAIN_ID (set in os.environ for the module)."""
    domain, handle = _acquire_domain()
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("ROS_DOMAIN_ID", str(domain))
        patch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        launch = NodeProcess([sys.executable, "-m", "pushlearn_cli", "launch",
                              "pushlearn_bringup", "graph.launch.xml", "mode:=realtime"],
                             tmp_path_factory.mktemp("graph") / "launch.log")
        try:
            assert launch.wait_for_output("mode realtime", timeout=60), launch.output()
            assert launch.wait_for_output("[model]: gating model", timeout=60), launch.output()
            yield launch
        finally:
            launch.stop()
            _release_domain(handle)


def ok(*argv):
    result = run_ros2(*argv, timeout=60)
    assert result.returncode == 0, (argv, result)
    return result


def test_param_set_and_dump(graph):
    assert ok("param", "set", "/sim", "marker_rate", "2.0").stdout == "Set parameter successful\n"
    dumped = yaml.safe_load(ok("param", "dump", "/sim").stdout)
    parameters = dumped["/sim"]["ros__parameters"]
    assert parameters["marker_rate"] == 2.0  # the value just set (declared default 10.0)
    assert parameters["mode"] == "realtime" and parameters["scenario"] == "thesis"
    assert parameters["steps_per_frame"] == 10 and parameters["physics_step"] == 0.001
    assert parameters["wait_for_recorder"] is False
    assert list(dumped) == ["/sim"] and list(parameters) == sorted(parameters)
    refused, unknown = side_by_side(["param", "set", "/sim", "marker_rate", "fast"],
                                    ["param", "dump", "/nobody", "--spin-time", "4"])
    # a string for a double: refused by the node, exit 0 as ros2cli (stderr may start with the
    # warning that discovery had not settled, on a loaded machine)
    assert refused.returncode == 0 and refused.stdout == "", refused
    assert refused.stderr.splitlines()[-1].startswith("Setting parameter failed"), refused
    assert unknown.returncode == 1 and "Node not found" in unknown.stderr


def side_by_side(*argvs):
    """`ros2 ARGV` for each of `argvs`, run at the same time (each waits for discovery);
    their CompletedProcess results."""
    processes = [subprocess.Popen([sys.executable, "-m", "pushlearn_cli", *argv],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                 for argv in argvs]
    results = []
    for argv, process in zip(argvs, processes, strict=True):
        stdout, stderr = process.communicate(timeout=60)
        results.append(subprocess.CompletedProcess(argv, process.returncode, stdout, stderr))
    return results


def periodic_reports(argv, pattern, count):
    """Start `ros2 ARGV`, collect `count` matches of `pattern` (a report of two lines) in its
    stdout, then stop it with SIGINT; returns (matches, exit status, all it printed)."""
    process = subprocess.Popen([sys.executable, "-m", "pushlearn_cli", *argv],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    text, matches = "", []
    try:
        timer = _kill_after(process, REPORT_TIMEOUT)
        for line in process.stdout:
            text += line
            matches = pattern.findall(text)
            if len(matches) >= count:
                break
        timer.cancel()
        process.send_signal(signal.SIGINT)
        status = process.wait(timeout=30)
        text += process.stdout.read()
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert len(matches) >= count, text
    return matches, status, text


def _kill_after(process, seconds):
    timer = threading.Timer(seconds, process.kill)
    timer.start()
    return timer


BW_REPORT = re.compile(r"([\d.]+) (B|KB|MB)/s from (\d+) messages\n"
                       r"\tMessage size mean: ([\d.]+) \2 min: ([\d.]+) \2 max: ([\d.]+) \2\n")
DELAY_REPORT = re.compile(r"average delay: (-?[\d.]+)\n\tmin: (-?[\d.]+)s max: (-?[\d.]+)s "
                          r"std dev: ([\d.]+)s window: (\d+)\n")


def test_topic_bw(graph):
    reports, status, text = periodic_reports(["topic", "bw", "/world_state", "-w", "20"],
                                             BW_REPORT, 3)
    assert status == 2, text[-3000:]  # Ctrl-C, as ros2cli
    for rate, unit, count, mean, minimum, maximum in reports:
        assert 2 <= int(count) <= 20
        assert float(minimum) <= float(mean) <= float(maximum)
        scale = {"B": 1, "KB": 1e3, "MB": 1e6}[unit]
        assert 100 < float(mean) * scale < 10_000  # a WorldState of two models
        # the rate is the window's bytes over its time span: at most 100 frames/s of them
        assert 0 < float(rate) * scale <= 1.5 * 100 * float(maximum) * scale
    assert int(reports[-1][2]) == 20


def test_topic_delay(graph):
    reports, status, text = periodic_reports(["topic", "delay", "/world_state", "-s"],
                                             DELAY_REPORT, 2)
    assert status == 2, text[-3000:]
    for mean, minimum, maximum, _std_dev, window in reports:
        # with -s the clock follows /clock, published with each frame: stamp and arrival
        # are the same simulated time, give or take the frames received in between
        assert float(minimum) <= float(mean) <= float(maximum) < 0.5
        assert int(window) >= 1
    assert int(reports[-1][4]) > int(reports[0][4])
    headerless = run_ros2("topic", "delay", "/scene_markers")
    assert headerless.returncode == 1 and "msg does not have header" in headerless.stderr


def test_a_ros2cli_script_runs_unchanged(graph, tmp_path):
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}"
                                f"{os.environ.get('PATH', '')}")
    result = subprocess.run(["bash", str(SCRIPT), str(tmp_path)], capture_output=True,
                            text=True, timeout=300, env=env)
    assert result.returncode == 0, (result.stdout, result.stderr)
    assert result.stdout.endswith("ros2cli script passed\n")
    count = int(re.search(r"Topic: /world_state \| Type: pushlearn_msgs/msg/WorldState \| "
                          r"Count: (\d+)", result.stdout).group(1))
    assert count > 0
