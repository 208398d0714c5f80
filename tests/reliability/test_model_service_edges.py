"""Edges of the model node's goals, services and start-up (issue 13, cases 6-8), over DDS
against real simulator and model node processes.

- Case 6: a move_to_target goal already within tolerance succeeds at once with reached,
  frames 0 and the real errors.
- Case 7: a start_run whose run never comes blocks goals only until reset_model, which
  drops it and says so.
- Case 8: snapshot paths that are relative or hold a NUL byte are refused (services and
  the snapshot_path parameter); a params file that is no YAML gives the nodes' and the
  runners' one-line ``cannot start:`` error.
"""

import os
from pathlib import Path

import pytest
from action_msgs.msg import GoalStatus
from centre_push import assert_no_traceback
from conftest import installed_executable
from pushlearn_models.core.snapshot import SnapshotError
from pushlearn_models.model_node import checked_snapshot_path
from std_srvs.srv import Trigger

from pushlearn_msgs.action import MoveToTarget
from pushlearn_msgs.msg import ActuatorCommand
from pushlearn_msgs.srv import Snapshot, StartRun

pytest_plugins = ("node_fixtures",)


def blue_position(client):
    client.wait(lambda: client.worlds, what="a world state")
    return next(m for m in client.worlds[-1].models if m.name == "blue").pose.position


def pursue(client, **goal):
    """Send a move_to_target goal for the blue block; its (status, result)."""
    request = MoveToTarget.Goal(object="blue", yaw=0.0, tolerance=0.01, max_frames=3000)
    for name, value in goal.items():
        setattr(request, name, value)
    assert client.goals.wait_for_server(timeout_sec=20)
    handle = client.result(client.goals.send_goal_async(request))
    assert handle.accepted
    outcome = client.result(handle.get_result_async())
    return outcome.status, outcome.result


def test_a_goal_within_tolerance_succeeds_at_once_with_the_real_errors(client, sim,
                                                                       start_model):
    model = start_model("model:=gating")
    client.wait_model_ready()
    blue = blue_position(client)
    status, result = pursue(client, x=blue.x + 0.003, y=blue.y)
    assert status == GoalStatus.STATUS_SUCCEEDED
    assert (result.reached, result.frames, result.message) == (True, 0, "")
    assert result.position_error == pytest.approx(0.003, abs=1e-9)
    assert result.orientation_error < 1e-9
    assert "move_to_target succeed: reached=True after 0 frames" in model.output()
    assert_no_traceback(sim, model)


def test_a_start_run_whose_run_never_comes_blocks_goals_until_reset_model(client, sim,
                                                                          start_model):
    model = start_model("model:=gating")
    client.wait_model_ready()
    status = client.fresh_status()
    never = status["run"] + 5
    request = StartRun.Request(mode=StartRun.Request.MODE_TRAIN, cmd=ActuatorCommand.MOVE,
                               frames=10, run=never, frame=0)
    request.direction.y = 0.5
    assert client.call("start_run", request).success
    blue = blue_position(client)
    status, result = pursue(client, x=blue.x + 0.2, y=blue.y, max_frames=5)
    assert status == GoalStatus.STATUS_ABORTED
    assert result.message == ("goal rejected: another run is active: a scripted run of 10 "
                              f"frames, waiting for frame 0 of run {never} (reset_model "
                              "drops it)")
    reset = client.call("reset_model", Trigger.Request())
    assert reset.success
    assert reset.message == ("fresh gating model; dropped a scripted run of 10 frames, "
                             f"waiting for frame 0 of run {never}")
    status, result = pursue(client, x=blue.x + 0.2, y=blue.y, max_frames=5)
    assert (result.frames, result.message) == (5, "not reached within 5 frames")
    assert_no_traceback(sim, model)


def test_relative_snapshot_paths_are_refused_and_nothing_is_written(client, sim, start_model):
    model = start_model("model:=gating")
    client.wait_model_ready()
    workdir = Path(os.readlink(f"/proc/{model.proc.pid}/cwd"))
    for name, service in (("save", "save_model"), ("load", "load_model")):
        # a NUL ends the path on its way through rclpy's C message: "model_issue13" arrives
        for path in ("model_issue13.npz", "model_issue13\x00/tmp/elsewhere.npz"):
            answer = client.call(service, Snapshot.Request(path=path))
            assert not answer.success
            assert answer.message.startswith(f"{name} failed: snapshot path 'model_issue13")
            assert answer.message.endswith("is relative; give an absolute path")
    assert not list(workdir.glob("model_issue13*"))
    assert_no_traceback(sim, model)


@pytest.mark.parametrize("path, text", [
    ("/tmp/a\x00b.npz", "contains a NUL byte"),
    ("model.npz", "is relative; give an absolute path"),
    ("../model.npz", "is relative"),
])
def test_snapshot_paths_must_be_absolute_and_without_nul(path, text):
    with pytest.raises(SnapshotError, match=text):
        checked_snapshot_path(path)
    assert checked_snapshot_path("/tmp/model.npz") == "/tmp/model.npz"


@pytest.mark.parametrize("package, executable, node, text, message", [
    ("pushlearn_models", "model_node", "model", "model:\n  ros__parameters:\n    model: [gating\n",
     "Couldn't parse params file"),
    ("pushlearn_sim", "sim_node", "sim", "sim:\n  ros__parameters: {mode: lockstep\n",
     "Couldn't parse params file"),
    ("pushlearn_models", "push_task_runner", "push_task_runner",
     "push_task_runner:\n  ros__parameters:\n    folds: [1\n", "Couldn't parse params file"),
    ("pushlearn_models", "model_node", "model",
     "model:\n  ros__parameters:\n    snapshot_path: model.npz\n",
     "parameter snapshot_path: snapshot path 'model.npz' is relative"),
])
def test_a_params_file_that_is_no_yaml_or_a_relative_snapshot_path_refuses_to_start(
        start_process, tmp_path, package, executable, node, text, message):
    params = tmp_path / f"{node}_params.yaml"
    params.write_text(text)
    proc = start_process([installed_executable(package, executable), "--ros-args",
                          "--params-file", str(params)], name=executable)
    assert proc.proc.wait(timeout=30) == 1
    output = proc.output()
    lines = [line for line in output.splitlines() if "cannot start:" in line]
    assert len(lines) == 1 and message in lines[0], output
    assert "Traceback" not in output and "/project/src" not in output, output
