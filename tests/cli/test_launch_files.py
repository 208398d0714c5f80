"""`ros2 launch` without processes: each tag and substitution of the XML subset read into
known commands (pushlearn_cli.launch), the errors for what is not supported, the project's
installed launch files, and the process supervision (prefixed output, on_exit=shutdown,
SIGINT escalated to SIGTERM) with plain Python processes."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest
from ament_index_python.packages import get_package_share_directory
from pushlearn_cli.launch.launch_xml import (
    LaunchDescription,
    ProcessDescription,
    declared_arguments,
    read_launch_file,
)
from pushlearn_cli.launch.processes import LaunchRun
from pushlearn_cli.launch.substitutions import (
    Context,
    LaunchFileError,
    Substitution,
    parse,
    substitute,
)
from pushlearn_cli.main import main
from pushlearn_cli.verbs.launch import format_declared_arguments
from ros2_helpers import make_fake_prefix


@pytest.fixture
def prefix(tmp_path, monkeypatch):
    """A fake install prefix (package cli_probe, executable param_node) on the index."""
    fake = make_fake_prefix(tmp_path)
    (fake / "share" / "cli_probe").mkdir()
    monkeypatch.setenv("AMENT_PREFIX_PATH",
                       f"{fake}{os.pathsep}{os.environ.get('AMENT_PREFIX_PATH', '')}")
    return fake


def write_launch(path, body):
    path.write_text(f"<launch>\n{textwrap.dedent(body)}\n</launch>\n")
    return path


def commands(path, **arguments):
    """The ros-args (after the executable) of every process the file starts."""
    description = read_launch_file(path, arguments)
    return [list(process.command[process.command.index("--ros-args"):])
            if "--ros-args" in process.command else [] for process in description.processes]


def test_substitution_grammar():
    assert parse("a$(var x)b") == ["a", Substitution("var", (("x",),)), "b"]
    assert parse("$(env HOME 'd $(var y)')") == [
        Substitution("env", (("HOME",), ("d ", Substitution("var", (("y",),)))))]
    assert parse("costs $5 and $(var x)") == ["costs $5 and ", Substitution("var", (("x",),))]
    for text, message in (("$(var x", r"expected '\)'"), ("$()", "name must follow"),
                          ("$(env 'a)", "unterminated")):
        with pytest.raises(LaunchFileError, match=message):
            parse(text)


def test_each_substitution_has_its_known_value(prefix, monkeypatch):
    monkeypatch.setenv("PL_LAUNCH_TEST", "set")
    monkeypatch.delenv("PL_LAUNCH_UNSET", raising=False)
    context = Context({"x": "1", "y": "two"}, "/a/b/c.launch.xml")
    assert substitute("v$(var x)-$(var y)", context) == "v1-two"
    assert substitute("$(env PL_LAUNCH_TEST)", context) == "set"
    assert substitute("$(env PL_LAUNCH_UNSET 'fallback $(var x)')", context) == "fallback 1"
    assert substitute("[$(optenv PL_LAUNCH_UNSET)]", context) == "[]"
    assert substitute("$(optenv PL_LAUNCH_TEST no)", context) == "set"
    assert substitute("$(find-pkg-share cli_probe)/x", context) == f"{prefix}/share/cli_probe/x"
    assert substitute("$(find-pkg-prefix cli_probe)", context) == str(prefix)
    assert substitute("$(dirname)|$(filename)", context) == "/a/b|/a/b/c.launch.xml"
    for text, message in (("$(var nope)", "launch configuration 'nope' does not exist"),
                          ("$(env PL_LAUNCH_UNSET)", "environment variable 'PL_LAUNCH_UNSET'"),
                          ("$(find-pkg-share no_such_pkg)", "package 'no_such_pkg' not found"),
                          ("$(var)", r"\$\(var\) takes 1 argument"),
                          ("$(eval 1+1)", r"'\$\(eval\)' is not supported")):
        with pytest.raises(LaunchFileError, match=message):
            substitute(text, context)


def test_node_params_remaps_args_namespace(prefix, tmp_path):
    path = write_launch(tmp_path / "n.launch.xml", """
        <node pkg="cli_probe" exec="param_node" name="n1" namespace="ns" args="a 'b c'"
              output="screen" on_exit="shutdown">
          <param name="gain" value="2.5"/>
          <param name="group"><param name="inner" value="[1, 2]"/></param>
          <param from="$(dirname)/p.yaml"/>
          <remap from="out" to="/elsewhere"/>
        </node>
        <node pkg="cli_probe" exec="param_node"/>""")
    description = read_launch_file(path, {})
    first, second = description.processes
    executable = str(prefix / "lib" / "cli_probe" / "param_node")
    assert first.name == "param_node" and first.shutdown_on_exit
    assert list(first.command) == [
        executable, "a", "b c", "--ros-args", "-r", "__node:=n1", "-r", "__ns:=/ns",
        "-p", "gain:=2.5", "-p", "group.inner:=[1, 2]", "--params-file", f"{tmp_path}/p.yaml",
        "-r", "out:=/elsewhere"]
    assert list(second.command) == [executable] and not second.shutdown_on_exit


def test_arg_let_and_command_line_arguments(prefix, tmp_path):
    path = write_launch(tmp_path / "a.launch.xml", """
        <arg name="gain" default="1.0" description="the gain"/>
        <arg name="who" description="required"/>
        <let name="label" value="$(var who)-$(var gain)"/>
        <node pkg="cli_probe" exec="param_node">
          <param name="label" value="$(var label)"/>
        </node>""")
    assert commands(path, who="me") == [["--ros-args", "-p", "label:=me-1.0"]]
    assert commands(path, who="me", gain="3") == [["--ros-args", "-p", "label:=me-3"]]
    with pytest.raises(LaunchFileError, match="missing required argument 'who' "
                                              r"\(description: 'required'\)"):
        read_launch_file(path, {})
    assert declared_arguments(path)[0].default == "1.0"
    assert format_declared_arguments(declared_arguments(path)) == (
        "Arguments (pass arguments as '<name>:=<value>'):\n\n    'gain':\n        the gain\n"
        "        (default: '1.0')\n\n    'who':\n        required")


def test_group_scope_namespaces_and_conditions(prefix, tmp_path):
    path = write_launch(tmp_path / "g.launch.xml", """
        <let name="v" value="outer"/>
        <group>
          <push-ros-namespace namespace="robot"/>
          <let name="v" value="inner"/>
          <node pkg="cli_probe" exec="param_node"><param name="v" value="$(var v)"/></node>
          <group>
            <push_ros_namespace namespace="arm"/>
            <node pkg="cli_probe" exec="param_node" namespace="tool"/>
            <node pkg="cli_probe" exec="param_node" namespace="/abs"/>
          </group>
        </group>
        <node pkg="cli_probe" exec="param_node"><param name="v" value="$(var v)"/></node>
        <group scoped="false"><let name="v" value="leaked"/></group>
        <node pkg="cli_probe" exec="param_node" if="$(var on)">
          <param name="v" value="$(var v)"/>
        </node>
        <node pkg="cli_probe" exec="param_node" unless="$(var on)"/>""")
    assert commands(path, on="true") == [
        ["--ros-args", "-r", "__ns:=/robot", "-p", "v:=inner"],
        ["--ros-args", "-r", "__ns:=/robot/arm/tool"],
        ["--ros-args", "-r", "__ns:=/abs"],
        ["--ros-args", "-p", "v:=outer"],
        ["--ros-args", "-p", "v:=leaked"]]
    assert commands(path, on="0")[-1] == []
    with pytest.raises(LaunchFileError, match="condition value must be true/false"):
        read_launch_file(path, {"on": "maybe"})


def test_include_passes_args_and_keeps_them_set(prefix, tmp_path):
    write_launch(tmp_path / "inner.launch.xml", """
        <arg name="gain" default="1"/>
        <arg name="inner_only" default="from-inner"/>
        <node pkg="cli_probe" exec="param_node"><param name="gain" value="$(var gain)"/></node>""")
    path = write_launch(tmp_path / "outer.launch.xml", """
        <group>
          <push-ros-namespace namespace="sub"/>
          <include file="$(dirname)/inner.launch.xml"><arg name="gain" value="7"/></include>
        </group>
        <include file="$(dirname)/inner.launch.xml"/>
        <node pkg="cli_probe" exec="param_node">
          <param name="x" value="$(var inner_only)"/>
        </node>""")
    assert commands(path) == [["--ros-args", "-r", "__ns:=/sub", "-p", "gain:=7"],
                              ["--ros-args", "-p", "gain:=1"],
                              ["--ros-args", "-p", "x:=from-inner"]]


@pytest.mark.parametrize("body, message", [
    ('<executable cmd="ls"/>', "tag <executable> is not supported"),
    ('<node pkg="cli_probe" exec="param_node" respawn="true"/>',
     "attribute 'respawn' is not supported"),
    ('<node pkg="cli_probe" exec="param_node" on_exit="restart"/>', "on_exit must be 'shutdown'"),
    ('<node pkg="cli_probe" exec="param_node"><env name="A" value="1"/></node>',
     "child <env> is not supported"),
    ('<node pkg="cli_probe" exec="param_node"><param name="a"/></node>',
     "either a value attribute or nested params"),
    ('<node exec="param_node"/>', "attribute 'pkg' is required"),
    ('<node pkg="cli_probe" exec="no_such_exe"/>', "No executable 'no_such_exe'"),
    ('<include file="/nonexistent.launch.xml"/>', "cannot read launch file"),
    ('<include file="$(dirname)/other.launch.py"/>', "only XML launch files (.xml) are supported"),
])
def test_unsupported_or_invalid_content_is_one_clear_error(prefix, tmp_path, capsys, body,
                                                           message):
    path = write_launch(tmp_path / "bad.launch.xml", body)
    assert main(["launch", str(path)]) == 1
    error = capsys.readouterr().err
    assert error.startswith("ros2: error: ") and message in error, error
    assert error.count("\n") == 1 and "Traceback" not in error


def test_command_line_errors(prefix, tmp_path, capsys):
    (tmp_path / "bad.launch.xml").write_text("<launch><node")
    assert main(["launch", str(tmp_path / "bad.launch.xml")]) == 1
    assert "not well-formed XML" in capsys.readouterr().err
    assert main(["launch", "cli_probe", "none.launch.xml"]) == 1
    assert "file 'none.launch.xml' was not found in the share directory of package " \
           "'cli_probe'" in capsys.readouterr().err
    path = write_launch(tmp_path / "ok.launch.xml", "")
    assert main(["launch", str(path), "broken"]) == 1
    assert "malformed launch argument 'broken'" in capsys.readouterr().err
    assert main(["launch", "-s", str(path)]) == 0
    assert capsys.readouterr().out == ("Arguments (pass arguments as '<name>:=<value>'):\n\n"
                                       "  No arguments.\n")


def installed_launch_file(name):
    return os.path.join(get_package_share_directory("pushlearn_bringup"), "launch", name)


def test_the_project_launch_files_read_into_their_graphs():
    push_task = read_launch_file(installed_launch_file("push_task.launch.xml"),
                                 {"namespace": "task", "train_runs": "[1, 2]"})
    assert [p.name for p in push_task.processes] == ["sim_node", "model_node",
                                                     "push_task_runner"]
    assert [p.shutdown_on_exit for p in push_task.processes] == [False, False, True]
    sim, model, runner = (list(p.command) for p in push_task.processes)
    assert all("__ns:=/task" in command for command in (sim, model, runner))
    assert "mode:=lockstep" in sim and "model:=gating" in model
    assert "train_runs:=[1, 2]" in runner and "out:=out/push_task" in runner

    demo = read_launch_file(installed_launch_file("demo.launch.xml"), {"out": "/tmp/d"})
    names = [p.name for p in demo.processes]
    assert names == ["sim_node", "model_node", "recorder", "push_task_runner"]
    sim, _, recorder, _ = (list(p.command) for p in demo.processes)
    assert "wait_for_recorder:=true" in sim
    assert recorder[-6:] == ["-a", "-o", "/tmp/d/bag", "--ros-args", "-p", "progress:=true"]

    move = read_launch_file(installed_launch_file("move_to_target.launch.xml"), {})
    assert [p.name for p in move.processes][-1] == "move_to_target_runner"
    assert "repetitions:=5" in list(move.processes[-1].command)


def python_process(name, code, shutdown_on_exit=False):
    return ProcessDescription(name, (sys.executable, "-c", code), shutdown_on_exit)


def after_file(path, code):
    """Python code that waits (up to 60 s) until `path` exists, then runs `code`."""
    return (f"import os, sys, time\nfor _ in range(1200):\n    if os.path.exists({str(path)!r}):"
            f" break\n    time.sleep(0.05)\n{code}")


def handler_then_file(path, handler):
    """Python code installing SIGINT's `handler`, then creating `path`, then sleeping."""
    return (f"import pathlib, signal, sys, time\nsignal.signal(signal.SIGINT, {handler})\n"
            f"pathlib.Path({str(path)!r}).touch()\ntime.sleep(60)")


def test_processes_output_is_prefixed_and_on_exit_shuts_the_rest_down(capfd, tmp_path):
    ready = tmp_path / "ready"
    description = LaunchDescription([
        python_process("waiter", handler_then_file(ready, "lambda *_: sys.exit(0)")),
        python_process("talker", after_file(ready, "print('one'); print('two', file=sys.stderr);"
                                                   " print('partial', end='')"),
                       shutdown_on_exit=True)])
    assert LaunchRun(description).run() == 0
    out = capfd.readouterr().out.splitlines()
    assert "[talker-2] one" in out and "[talker-2] two" in out and "[talker-2] partial" in out
    assert any(line.startswith("[INFO] [waiter-1]: process started with pid [") for line in out)
    assert any(line.startswith("[INFO] [talker-2]: process has finished cleanly") for line in out)
    assert ("[INFO] [launch]: process[talker-2] was required: shutting down launched system"
            in out)
    assert any(line.startswith("[INFO] [waiter-1]: process has finished cleanly") for line in out)


def test_a_process_that_cannot_start_is_reported_and_the_others_run(capfd, tmp_path):
    description = LaunchDescription([
        ProcessDescription("missing", (str(tmp_path / "no_such_program"),)),
        python_process("fine", "print('ran')")])
    assert LaunchRun(description).run() == 0
    out = capfd.readouterr().out.splitlines()
    assert out[0] == (f"[ERROR] [missing-1]: exception occurred while executing process: "
                      f"{tmp_path / 'no_such_program'}: No such file or directory")
    assert "[fine-2] ran" in out


def test_a_process_ignoring_sigint_is_escalated_to_sigterm(capfd, tmp_path):
    ready = tmp_path / "ready"
    description = LaunchDescription([
        python_process("stubborn", handler_then_file(ready, "signal.SIG_IGN")),
        python_process("quick", after_file(ready, "pass"), shutdown_on_exit=True)])
    assert LaunchRun(description, sigterm_timeout=0.5, sigkill_timeout=0.5).run() == 0
    out = capfd.readouterr().out
    assert ("[ERROR] [stubborn-1]: process[stubborn-1] failed to terminate '0.5' seconds after "
            "receiving 'SIGINT', escalating to 'SIGTERM'") in out
    assert "[ERROR] [stubborn-1]: process has died [pid " in out
    assert "exit code -15" in out


SLEEPER = '''#!{python}
import pathlib, signal, sys, time
signal.signal(signal.SIGINT, lambda *_: sys.exit(0))
pathlib.Path(sys.argv[1]).write_text(str(__import__("os").getpid()))
time.sleep(120)
'''


def launch_sleeper(prefix, tmp_path):
    """`ros2 launch` (a subprocess) of a file starting cli_probe/sleeper, which exits 0 on
    SIGINT; returns (launch process, the sleeper's pid once it handles SIGINT)."""
    sleeper = prefix / "lib" / "cli_probe" / "sleeper"
    sleeper.write_text(SLEEPER.format(python=sys.executable))
    sleeper.chmod(0o755)
    ready = tmp_path / "sleeper.pid"
    path = write_launch(tmp_path / "sleeper.launch.xml",
                        f'<node pkg="cli_probe" exec="sleeper" args="{ready}"/>')
    launch = subprocess.Popen([sys.executable, "-m", "pushlearn_cli", "launch", str(path)],
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 60
    while not (ready.exists() and ready.read_text()):
        assert launch.poll() is None and time.monotonic() < deadline, launch.stdout.read()
        time.sleep(0.05)
    return launch, int(ready.read_text())


def gone(pid, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.05)
    return False


def test_sigterm_to_ros2_launch_stops_its_processes_like_ctrl_c(prefix, tmp_path):
    launch, sleeper = launch_sleeper(prefix, tmp_path)
    launch.send_signal(signal.SIGTERM)
    output = launch.communicate(timeout=30)[0]
    assert launch.returncode == 0, output
    assert "[WARNING] [launch]: received SIGTERM, shutting down" in output
    assert f"[INFO] [sleeper-1]: process has finished cleanly [pid {sleeper}]" in output
    assert gone(sleeper)


def test_a_killed_ros2_launch_leaves_no_process(prefix, tmp_path):
    launch, sleeper = launch_sleeper(prefix, tmp_path)
    launch.kill()  # no chance to stop anything: the kernel's PR_SET_PDEATHSIG does
    launch.communicate(timeout=30)
    assert gone(sleeper)
