"""foxglove_bridge refuses what it cannot serve with one ``cannot start:`` line (exit 1, no
traceback): bad parameters, a type that is not installed, a port already taken."""

import socket

import pytest
from conftest import installed_executable

START_TIMEOUT = 60.0  # s: node start-up on a loaded 2-core machine


def bridge(start_process, *params):
    args = [installed_executable("pushlearn_viz", "foxglove_bridge"), "--ros-args"]
    for param in params:
        args += ["-p", param]
    proc = start_process(args, name="bridge")
    proc.proc.wait(timeout=START_TIMEOUT)
    return proc


@pytest.mark.parametrize("param, expected", [
    ("topics:=[clock]", "cannot start: topics: 'clock' is none of"),
    ("topics:=['x:nonexistent_msgs/msg/Thing']",  # YAML: quoted, for the colon
     "cannot start: message type nonexistent_msgs/msg/Thing is not installed"),
    ("port:=70000", "cannot start: parameter port must be an integer in [0, 65535]"),
    ("frame_period:=0.0", "cannot start: parameter frame_period must be in"),
])
def test_bad_parameters_refuse_to_start(start_process, param, expected):
    proc = bridge(start_process, param)
    assert proc.proc.returncode == 1, proc.output()
    assert expected in proc.output() and "Traceback" not in proc.output(), proc.output()


def test_a_port_in_use_refuses_to_start(start_process):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        proc = bridge(start_process, f"port:={port}")
    assert proc.proc.returncode == 1, proc.output()
    assert f"cannot start: cannot serve on 127.0.0.1:{port}:" in proc.output(), proc.output()
    assert "Traceback" not in proc.output()
