"""The experiment runners against a simulator and a model node, each in its own process
(thesis §5.2, §5.3), on tiny protocols."""

import json
import os
import signal

import pytest
from conftest import installed_executable
from pushlearn_models.evaluation import protocol

pytest_plugins = ("graph_client",)


def run_runner(start_process, exe, out, *params, timeout=120):
    args = [installed_executable("pushlearn_models", exe), "--ros-args", "-p", f"out:={out}"]
    for param in params:
        args += ["-p", param]
    runner = start_process(args, name=exe)
    runner.proc.wait(timeout)
    return runner


def test_push_task_runner_one_training_and_three_test_runs(sim, start_model, start_process,
                                                          tmp_path):
    start_model("model:=gating")
    runner = run_runner(start_process, "push_task_runner", tmp_path,
                        "experiment:=learning_curve", "train_runs:=[1]", "folds:=1",
                        "test_offsets:=[-0.35, 0.0, 0.105]")
    assert runner.proc.returncode == 0, runner.output()
    results = json.loads((tmp_path / "results.json").read_text())
    assert results["experiment"] == "learning_curve" and results["frames"] == 4 * 150
    (point,) = results["points"]
    assert point["n"] == 1 and [r["offset"] for r in point["runs"]] == [-0.35, 0.0, 0.105]
    miss, centre, side = point["runs"]
    # The run at -0.35 m passes the block; the centre and 0.105 m pushes move it.
    assert not miss["interacting"] and centre["interacting"] and side["interacting"]
    # The actuator moves at a known constant velocity: open loop still predicts it exactly.
    assert all(r["actuator"] < 0.005 for r in point["runs"])
    assert all(r["position"] < 0.5 for r in point["runs"])
    assert sum(point["node_counts"].values()) > 0
    assert results["summary"]["1"]["all"]["position"]["n"] == 3


def test_move_to_target_runner_trains_and_pursues_a_target(sim, start_model, start_process,
                                                           tmp_path):
    start_model("model:=gating")
    runner = run_runner(start_process, "move_to_target_runner", tmp_path, "targets:=[2]",
                        "repetitions:=1", "max_frames:=40", "train_frames:=60", timeout=180)
    assert runner.proc.returncode == 0, runner.output()
    results = json.loads((tmp_path / "results.json").read_text())
    (run,) = results["runs"]
    assert run["target"] == 3 and run["frames"] <= 40
    assert results["frames"] == len(protocol.TARGET_TRAINING_RUNS) * 60 + run["frames"]
    assert results["summary"]["runs"] == 1
    assert (tmp_path / "trained_model.npz").is_file()


def test_runner_without_a_graph_stops_with_a_clear_error(start_process, ros_domain, tmp_path):
    runner = run_runner(start_process, "push_task_runner", tmp_path, "timeout:=1.0",
                        timeout=30)
    assert runner.proc.returncode == 1
    assert "timed out after 3 s waiting for the simulator's world_state" in runner.output()


def test_runner_stops_with_a_clear_error_when_the_simulator_is_killed(sim, start_model,
                                                                      start_process, tmp_path):
    start_model("model:=gating")
    runner = start_process([installed_executable("pushlearn_models", "push_task_runner"),
                            "--ros-args", "-p", f"out:={tmp_path}", "-p", "timeout:=5.0",
                            "-p", "train_runs:=[30]"], name="runner")
    assert sim.wait_for_output("run 2 started", 60), sim.output() + runner.output()
    assert runner.proc.poll() is None, runner.output()
    os.killpg(sim.proc.pid, signal.SIGKILL)
    assert runner.proc.wait(30) == 1
    output = runner.output()
    assert "timed out after 5 s waiting for" in output or "did not answer within 5 s" in output


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_runner_stops_at_once_and_cleanly_on_a_signal(sim, start_model, start_process,
                                                      tmp_path, signum):
    start_model("model:=gating")
    runner = start_process([installed_executable("pushlearn_models", "push_task_runner"),
                            "--ros-args", "-p", f"out:={tmp_path}", "-p", "train_runs:=[30]"],
                           name="runner")
    assert sim.wait_for_output("run 3 started", 60), sim.output() + runner.output()
    os.killpg(runner.proc.pid, signum)
    assert runner.proc.wait(10) == 130, runner.output()
    output = runner.output()
    assert "Traceback" not in output and "FATAL" not in output, output
    assert not (tmp_path / "results.json").exists()
    # the graph it leaves behind still serves the next runner
    after = run_runner(start_process, "push_task_runner", tmp_path / "after",
                       "train_runs:=[1]", "test_offsets:=[0.0]")
    assert after.proc.returncode == 0, after.output()
    assert json.loads((tmp_path / "after" / "results.json").read_text())["frames"] == 300


@pytest.mark.parametrize("exe, param, says", [
    ("push_task_runner", "test_offsets:=[0]", "parameter test_offsets must be a list of doubles"),
    ("push_task_runner", "folds:=0", "parameter folds must be finite and > 0, got 0"),
    ("push_task_runner", "experiment:=juggling", "parameter experiment must be one of"),
    ("move_to_target_runner", "targets:=[7]", "parameter targets must be a non-empty list"),
    ("move_to_target_runner", "tolerance:=fine", "parameter tolerance must be a double"),
    ("model_node", "marker_rate:=-1.0", "parameter marker_rate must be finite and >= 0"),
    ("model_node", "model:=oracle", "parameter model must be one of gating, interaction"),
])
def test_wrong_parameter_refuses_to_start_with_one_line(start_process, tmp_path, exe, param,
                                                       says):
    proc = start_process([installed_executable("pushlearn_models", exe), "--ros-args",
                          "-p", f"out:={tmp_path}", "-p", param], name=exe)
    assert proc.proc.wait(30) == 1
    output = proc.output()
    lines = [line for line in output.splitlines() if "cannot start" in line]
    assert len(lines) == 1 and says in lines[0], output
    assert "Traceback" not in output
