"""`ros2 launch pushlearn_bringup push_task.launch.xml` as a user starts it: the graph's
nodes come up in the namespace given as launch argument (seen by `ros2 node list`), and one
SIGINT to the launch process alone stops every process it started."""

import os
import re
import signal
import sys

from ros2_helpers import ros2_until

# Generous bounds for 2 loaded cores: node start-up (PyBullet, numpy imports) and the
# shutdown, which launch escalates to SIGTERM after 5 s and SIGKILL after 10 s.
START_TIMEOUT = 90.0
STOP_TIMEOUT = 30.0
NODES = ("/task/model", "/task/push_task_runner", "/task/sim")


def pid_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_push_task_launch_starts_the_graph_and_stops_on_sigint(start_process, tmp_path):
    launch = start_process([sys.executable, "-m", "pushlearn_cli", "launch",
                            "pushlearn_bringup", "push_task.launch.xml", "namespace:=task",
                            "folds:=3", "train_runs:=[30]", f"out:={tmp_path / 'out'}"],
                           name="launch")
    assert launch.wait_for_output("[task.model]: gating model", timeout=START_TIMEOUT), \
        launch.output()
    listed = ros2_until(lambda result: set(NODES) <= set(result.stdout.split()),
                        "node", "list")
    assert set(NODES) <= set(listed.stdout.split()), (listed, launch.output())
    started = [int(pid) for pid in re.findall(r"process started with pid \[(\d+)\]",
                                              launch.output())]
    assert len(started) == 3, launch.output()

    launch.proc.send_signal(signal.SIGINT)  # the launch process only, not its group
    assert launch.proc.wait(timeout=STOP_TIMEOUT) == 0, launch.output()
    output = launch.output()
    assert "[WARNING] [launch]: user interrupted with ctrl-c (SIGINT)" in output
    for name, pid in zip(("sim_node-1", "model_node-2"), started, strict=False):
        assert f"[INFO] [{name}]: process has finished cleanly [pid {pid}]" in output, output
    # the runner, stopped mid-experiment, exits 130 (interrupted) or cleanly if it had finished
    assert re.search(rf"\[push_task_runner-3\]: process has (finished cleanly|died \[pid "
                     rf"{started[2]}, exit code 130)", output), output
    assert "escalating" not in output
    assert not [pid for pid in started if pid_alive(pid)]
