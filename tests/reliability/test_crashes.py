"""Node crashes (issue 6, "Faults").

- The model node killed with SIGKILL and started again from its periodic snapshot predicts
  exactly what it predicted before the kill (and has the same node counts).
- The simulator killed with SIGKILL: the runner notices the silence within its timeout and
  stops with a clear message and exit status 1; the model node reports the silence.
- A runner started before the simulator waits for it and then completes.
"""

import os
import signal
import time

from conftest import installed_executable
from std_srvs.srv import Trigger

from pushlearn_msgs.srv import StartRun

pytest_plugins = ("node_fixtures",)

TEST_MODE = StartRun.Request.MODE_TEST
RUNNER_TIMEOUT = 8.0  # s; the runner's limit for every wait (2 s is too tight on a busy host)


def prediction_after_reset(client):
    """The model's open-loop prediction of frame 1 of a fresh run from the start pose with
    the push (0, 0.5) m/s (a test run: nothing is learned)."""
    run = client.worlds[-1].run
    assert client.call("reset", Trigger.Request()).success
    client.wait(lambda: client.worlds[-1].run == run + 1, what="the reset world")
    client.drive(1, mode=TEST_MODE)
    (predicted,) = [p for p in client.predictions if p.run == run + 1 and p.frame == 1]
    return [(m.name, m.pose.position.x, m.pose.position.y, m.pose.orientation.z)
            for m in predicted.models]


def test_sigkill_and_restart_from_the_snapshot_predicts_as_before(client, sim, start_model,
                                                                  tmp_path):
    path = str(tmp_path / "periodic.npz")
    params = ("model:=gating", f"snapshot_path:={path}", "snapshot_every_frames:=1")
    model = start_model(*params)
    client.wait_model_ready()
    client.drive(60)
    before = prediction_after_reset(client)
    status = client.fresh_status()
    assert status["learned_since_snapshot"] == 0 and status["learned"] == 60
    os.killpg(model.proc.pid, signal.SIGKILL)
    model.proc.wait(10)
    restarted = start_model(*params, name="restarted")
    assert restarted.wait_for_output("resumed from snapshot", 10), restarted.output()
    client.status.clear()
    client.wait_model_ready()
    assert client.status[-1]["node_counts"] == status["node_counts"]
    client.predictions.clear()
    assert prediction_after_reset(client) == before


def start_runner(start_process, tmp_path, *params, tests=1):
    offsets = ", ".join(f"{0.01 * i:.2f}" for i in range(tests))
    args = [installed_executable("pushlearn_models", "push_task_runner"), "--ros-args",
            "-p", f"out:={tmp_path}", "-p", "experiment:=learning_curve",
            "-p", "train_runs:=[1]", "-p", "folds:=1", "-p", f"test_offsets:=[{offsets}]"]
    for param in params:
        args += ["-p", param]
    return start_process(args, name="push_task_runner")


def test_simulator_sigkill_stops_the_runner_with_a_clear_error(sim, start_model,
                                                               start_process, tmp_path):
    start_model("model:=gating")
    runner = start_runner(start_process, tmp_path, f"timeout:={RUNNER_TIMEOUT}", tests=30)
    assert sim.wait_for_output("run 2 started", 60), sim.output()
    assert runner.proc.poll() is None, runner.output()
    os.killpg(sim.proc.pid, signal.SIGKILL)
    killed_at = time.monotonic()
    assert runner.proc.wait(timeout=30) == 1, runner.output()
    waited = time.monotonic() - killed_at
    assert "timed out after" in runner.output(), runner.output()
    assert "Traceback" not in runner.output()
    assert waited < 3 * RUNNER_TIMEOUT
    print(f"runner stopped {waited:.1f} s after the simulator was killed "
          f"(timeout {RUNNER_TIMEOUT:g} s)")
    assert not (tmp_path / "results.json").exists()


def test_simulator_sigkill_is_reported_by_the_model_node(client, sim, start_model):
    model = start_model("model:=gating")
    client.wait_model_ready()
    client.drive(5)
    os.killpg(sim.proc.pid, signal.SIGKILL)
    sim.proc.wait(10)
    assert model.wait_for_output("no world state", 10), model.output()


def test_runner_started_before_the_simulator_waits_for_it(start_process, start_model,
                                                          tmp_path):
    runner = start_runner(start_process, tmp_path, "timeout:=5.0")
    time.sleep(4.0)
    assert runner.proc.poll() is None, runner.output()  # still waiting, not failed
    sim = start_process([installed_executable("pushlearn_sim", "sim_node")], name="sim")
    assert sim.wait_for_output("scenario", 30), sim.output()
    start_model("model:=gating")
    assert runner.proc.wait(timeout=120) == 0, runner.output()
    assert (tmp_path / "results.json").is_file()
