"""pushlearn_common.starter_watch: a node stops once the script that started it has ended."""

import subprocess
import sys
import time

import pytest
from pushlearn_common.starter_watch import STOP_WITH_VARIABLE, process_alive, starter_pid

# A stand-in node: it watches the pid in its environment and prints what SIGTERM told it.
NODE = """
import signal, sys, time
from pushlearn_common.starter_watch import stop_with_starter
signal.signal(signal.SIGTERM, lambda *_: (print("SIGTERM", flush=True), sys.exit(0)))
print("watching", stop_with_starter("stand-in"), flush=True)
time.sleep(60)
sys.exit(3)
"""


@pytest.mark.parametrize("value, pid", [(None, None), ("", None), (" 4242 ", 4242)])
def test_starter_pid_of_the_variable(value, pid):
    environ = {} if value is None else {STOP_WITH_VARIABLE: value}
    assert starter_pid(environ) == pid


@pytest.mark.parametrize("value", ["abc", "-5", "1", "0", "12.5"])
def test_a_value_that_is_no_pid_is_refused(value):
    with pytest.raises(ValueError, match=f"{STOP_WITH_VARIABLE}='{value}' is not a process id"):
        starter_pid({STOP_WITH_VARIABLE: value})


def _stand_in(environ_value):
    env = {"PATH": "/usr/bin:/bin", "PYTHONPATH": ":".join(sys.path)}
    if environ_value is not None:
        env[STOP_WITH_VARIABLE] = environ_value
    return subprocess.Popen([sys.executable, "-c", NODE], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def test_the_node_gets_sigterm_once_its_starter_has_ended():
    starter = subprocess.Popen(["sleep", "60"])
    node = _stand_in(str(starter.pid))
    try:
        assert node.stdout.readline().strip() == f"watching {starter.pid}"
        time.sleep(0.6)  # two polls: the starter still runs, nothing happens
        assert node.poll() is None
        starter.kill()
        starter.wait()
        out, err = node.communicate(timeout=10)  # one poll period (0.25 s) after the end
    finally:
        starter.kill()
        node.kill()
    assert node.returncode == 0 and out.strip() == "SIGTERM"
    assert f"[stand-in] the script that started it (pid {starter.pid}) has ended: stopping" in err
    assert not process_alive(starter.pid)


def test_an_invalid_variable_is_said_and_nothing_is_watched():
    node = _stand_in("not-a-pid")
    try:
        assert node.stdout.readline().strip() == "watching None"
        assert "is not a process id: ignored" in node.stderr.readline()
    finally:
        node.kill()
        node.wait()
