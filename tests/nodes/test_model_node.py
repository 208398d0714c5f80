"""The model node in its own process, learning from the simulator node over DDS (§3.1,
Fig. 3.1): lock-step runs it drives, predictions, move_to_target goals, snapshots."""

import json
import math
import os
import signal
import time

from std_srvs.srv import Trigger

from pushlearn_msgs.action import MoveToTarget
from pushlearn_msgs.msg import ActuatorCommand
from pushlearn_msgs.srv import Snapshot, StartRun

pytest_plugins = ("graph_client",)


def total_nodes(status):
    return sum(status["node_counts"].values())


def test_model_learns_predicts_runs_open_loop_and_snapshots(client, sim, start_model, tmp_path):
    start_model("model:=gating")
    client.wait_model_ready()
    before = client.fresh_status()
    first = client.drive(60)
    client.wait(lambda: client.predictions and client.predictions[-1].frame == first + 60,
                what="the prediction of the last frame")
    after = client.fresh_status()
    assert after["learned"] >= 59 and after["rejected"] == 0
    assert total_nodes(after) > total_nodes(before)
    # Every command answers the frame it was sent for; every prediction is of the next one.
    # (The first world state this client saw may be the second frame.)
    assert [c.frame for c in client.commands] == list(range(first, first + 60))
    assert [p.frame for p in client.predictions] == list(range(first + 1, first + 61))
    # One-step predictions of the actuator: 0.5 m/s for 0.01 s per frame.
    last_real = {m.name: m for m in client.worlds[-1].models}["actuator"]
    last_pred = {m.name: m for m in client.predictions[-1].models}["actuator"]
    assert abs(last_pred.pose.position.y - last_real.pose.position.y) < 0.002

    # An open-loop test run (§5.2.1) feeds each prediction back and learns nothing.
    learned = after["learned"]
    first = client.drive(10, mode=StartRun.Request.MODE_TEST)
    client.wait(lambda: client.predictions[-1].frame == first + 10,
                what="the open-loop prediction of the tenth frame")
    assert client.fresh_status()["learned"] == learned
    bad = client.start_run(0)
    assert not bad.success and "at least one frame" in bad.message

    # Snapshots over services: save, fresh model, load gives the same node counts; a
    # missing file is refused and leaves the running model untouched.
    path = str(tmp_path / "gating.npz")
    saved = client.call("save_model", Snapshot.Request(path=path))
    assert saved.success, saved.message
    counts = json.loads(saved.node_counts)
    assert counts == after["node_counts"]
    assert client.call("reset_model", Trigger.Request()).success
    assert total_nodes(client.fresh_status()) < sum(counts.values())
    loaded = client.call("load_model", Snapshot.Request(path=path))
    assert loaded.success and json.loads(loaded.node_counts) == counts
    missing = client.call("load_model", Snapshot.Request(path=str(tmp_path / "none.npz")))
    assert not missing.success and "does not exist" in missing.message
    assert json.loads(missing.node_counts) == counts


def goal(obj="blue", x=0.6, y=0.7, yaw=0.0, tolerance=0.01, max_frames=3000):
    return MoveToTarget.Goal(object=obj, x=x, y=y, yaw=yaw, tolerance=tolerance,
                             max_frames=max_frames)


def wait_for_stop(client, after_frame):
    """Index in ``client.commands`` of the first stop (NOTHING) command that answers a frame
    after ``after_frame``, once it has arrived. A goal's result and its commands come on
    different topics, and this client may take the result first: under load it was 90-160
    commands behind the node when the result of a canceled goal came. (An earlier goal's stop
    may come more than once: the node sends its last command again while the frame it leads
    to has not come, and the simulator ignores the copy.)"""
    def first():
        return next((i for i, c in enumerate(client.commands)
                     if c.cmd == ActuatorCommand.NOTHING and c.frame > after_frame), None)

    client.wait(lambda: first() is not None, what="a goal's stop command")
    return first()


def send(client, request, feedback=None, accepted=True):
    """The goal handle of `request`, asserted accepted (or, with accepted=False, rejected)."""
    assert client.goals.wait_for_server(timeout_sec=20)
    handle = client.result(client.goals.send_goal_async(request, feedback_callback=feedback))
    assert handle.accepted == accepted
    return handle


def test_move_to_target_bad_goals_max_frames_and_cancel(client, sim, start_model):
    model = start_model("model:=gating")
    client.wait_model_ready()
    cases = {"unknown object 'green'": goal(obj="green"),
             "goal x not finite": goal(x=math.nan),
             "tolerance must be > 0": goal(tolerance=0.0),
             "max_frames must be > 0": goal(max_frames=0)}
    for reason, request in cases.items():  # rejected at goal time, the reason logged
        assert not send(client, request, accepted=False).accepted
        assert model.wait_for_output(f"move_to_target goal rejected: {reason}", 10), \
            model.output()

    handle = send(client, goal(max_frames=15))
    result = client.result(handle.get_result_async()).result
    assert not result.reached and result.frames == 15 and "within 15 frames" in result.message
    goal_id = bytes(handle.goal_id.uuid)

    def frames_fed_back():
        return [m.feedback.frame for m in client.goal_feedback
                if bytes(m.goal_id.uuid) == goal_id]

    # one per world state of the goal, in order: the commands sent so far (1 ... 15), then
    # the errors of the world the 15th command led to
    expected = [*range(1, 16), 15]
    client.wait(lambda: len(frames_fed_back()) >= len(expected), what="last feedback")
    assert frames_fed_back() == expected
    assert result.position_error > 0.4
    first_goal_stop = client.commands[wait_for_stop(client, -1)].frame

    feedback = []
    handle = send(client, goal(max_frames=3000), feedback.append)
    client.wait(lambda: len(feedback) >= 5, what="feedback of a running goal")
    client.result(handle.cancel_goal_async())
    outcome = client.result(handle.get_result_async())
    assert outcome.result.message == "canceled"
    first_stop = wait_for_stop(client, first_goal_stop)
    stop = client.commands[first_stop]
    assert stop.direction.x == stop.direction.y == 0.0
    assert all(c.cmd == ActuatorCommand.MOVE for c in client.commands[:first_stop]
               if c.frame > first_goal_stop)
    # The stop is applied (the simulator steps the frame it answers), then nothing drives:
    # the lock-step simulator waits for the next command while the model node is matched.
    # The actuator stands still in the frame after the stop.
    client.wait(lambda: client.world_frame() > stop.frame, timeout=30,
                what="the frame after the stop")
    after_stop = [w for w in client.worlds if w.frame == stop.frame + 1]
    assert after_stop
    for after in after_stop:
        actuator = {m.name: m for m in after.models}["actuator"]
        assert math.hypot(actuator.lin_vel.x, actuator.lin_vel.y) < 1e-6, after.frame

    # Passive: another controller answers the frames; the model learns and predicts. A
    # prediction is skipped when the next frame overtakes the command at the model node (it
    # would be late; they come on different topics): under load several in a row can be, so
    # the frames are answered until a prediction of one has come (at most 100 frames).
    learned = client.fresh_status()["learned"]
    passive = []

    def predicted_a_passive_frame():
        return any(p.frame - 1 in passive for p in client.predictions)

    while len(passive) < 10 or not predicted_a_passive_frame():
        assert len(passive) < 100, "no prediction of 100 passive frames"
        frame = client.world_frame()
        passive.append(frame)
        client.command(frame)
        client.wait(lambda f=frame: client.world_frame() > f, what=f"the frame after {frame}")
        settle = time.monotonic() + (1.0 if len(passive) >= 10 else 0.0)
        while not predicted_a_passive_frame() and time.monotonic() < settle:
            time.sleep(0.02)  # predictions come on their own topic: give them a moment
    # (status comes on another topic than the world states: waited for)
    client.wait(lambda: client.status[-1]["learned"] >= learned + len(passive) - 1,
                what="status: the passive frames learned")

    # No MOVE after the stop: of every actuator_command this client received after it, in
    # order, with the frame each answers, the MOVEs are exactly the passive answers this
    # client sent itself (it receives its own), each once; the model node sent none.
    def moves_after_stop():
        return [(c.frame, c.cmd, c.direction.x, c.direction.y)
                for c in client.commands[first_stop:] if c.cmd == ActuatorCommand.MOVE]

    client.wait(lambda: len(moves_after_stop()) >= len(client.sent),
                what="this client's own passive answers")
    assert moves_after_stop() == client.sent
    assert [frame for frame, *_ in client.sent] == passive


def test_silent_stream_is_reported_aborts_the_goal_and_is_served_again(client, sim,
                                                                        start_model):
    model = start_model("model:=gating", "silence_timeout:=1.0")
    client.wait_model_ready()
    feedback = []
    handle = send(client, goal(max_frames=3000), feedback.append)
    client.wait(lambda: len(feedback) >= 3, what="feedback of a running goal")
    assert client.call("pause", Trigger.Request()).success
    outcome = client.result(handle.get_result_async(), timeout=30)
    assert not outcome.result.reached
    assert outcome.result.message.startswith("no world state for "), outcome.result.message
    assert model.wait_for_output("while driving the actuator", 10), model.output()
    silent = float(outcome.result.message.split()[4])
    assert silent >= 1.0
    assert client.call("resume", Trigger.Request()).success
    # keeps serving: a run after the silence (in lock-step the world waits for the model's
    # next command, so the stream resumes with the run, or at once with a command held
    # while paused)
    client.drive(3)
    assert model.wait_for_output("world states resumed after", 20), model.output()
    assert client.fresh_status()["driving"] == ""


def test_a_goal_after_an_idle_silence_is_not_aborted_for_it(client, sim, start_model):
    """In lock-step the simulator publishes nothing while nothing drives: a model left idle
    longer than silence_timeout has reported the silence, and a goal sent then must not be
    aborted for it at the node's next watchdog tick, before the simulator could answer the
    goal's first command (the silent-stream test failed so on the loaded host: no feedback
    in 20 s). The simulator is held (SIGSTOP) for 1 s after the goal, well within the 3 s
    timeout, so that its first world state of the goal certainly comes after that tick."""
    model = start_model("model:=gating", "silence_timeout:=3.0")
    client.wait_model_ready()
    assert model.wait_for_output("no world state for", 30), model.output()  # idle > 3 s
    feedback = []
    os.killpg(sim.proc.pid, signal.SIGSTOP)
    try:
        handle = send(client, goal(max_frames=3000), feedback.append)
        time.sleep(1.0)  # the simulator held: the goal's first world state comes after this
    finally:
        os.killpg(sim.proc.pid, signal.SIGCONT)
    result = handle.get_result_async()
    client.wait(lambda: len(feedback) >= 3 or result.done(), 30,
                "feedback of the goal or its result")
    assert len(feedback) >= 3, result.result().result.message
    client.result(handle.cancel_goal_async())
    assert not client.result(result, timeout=30).result.message.startswith("no world state")


def test_a_model_that_got_no_cpu_does_not_take_it_for_silence(client, sim, start_model):
    """A model process stopped (SIGSTOP, as a starved one) for longer than silence_timeout
    gets its world states when it runs again: the goal goes on, it is not aborted for a
    silence of its own making. The default timeout of 5 s: a frame its middleware missed
    while stopped is repaired at the simulator's next heartbeat (every 0.1 s with the
    lock-step profile, 3 s with Fast DDS's default)."""
    model = start_model("model:=gating")
    client.wait_model_ready()
    feedback = []
    handle = send(client, goal(max_frames=3000), feedback.append)
    client.wait(lambda: len(feedback) >= 3, what="feedback of a running goal")
    os.killpg(model.proc.pid, signal.SIGSTOP)
    try:
        time.sleep(6.0)  # longer than silence_timeout (5 s) without a tick of the model
    finally:
        os.killpg(model.proc.pid, signal.SIGCONT)
    resumed = len(feedback)
    client.wait(lambda: len(feedback) >= resumed + 20, what="feedback after the stop")
    client.result(handle.cancel_goal_async())
    outcome = client.result(handle.get_result_async(), timeout=30)
    assert not outcome.result.message.startswith("no world state"), outcome.result.message
    assert "no world state for" not in model.output(), model.output()


def test_status_keeps_its_rate_while_every_frame_takes_longer_than_its_period(client, sim,
                                                                               start_model):
    start_model("model:=gating", "processing_delay:=1.5", "frame_budget:=1.0")
    client.wait_model_ready()
    before = client.fresh_status()
    assert client.start_run(4).success
    client.wait(lambda: client.status[-1]["frames"] > before["frames"], what="a busy frame")
    count, started = len(client.status), time.monotonic()
    time.sleep(3.0)  # two frames of 1.5 s: a timer between callbacks would run twice
    rate = (len(client.status) - count) / (time.monotonic() - started)
    assert rate >= 1.5, rate
    client.wait(lambda: client.status[-1]["overruns"] >= 2, what="overruns reported")


def test_sigkill_and_restart_from_the_periodic_snapshot(client, sim, start_model, tmp_path):
    path = str(tmp_path / "periodic.npz")
    params = ("model:=gating", f"snapshot_path:={path}", "snapshot_every_frames:=1")
    model = start_model(*params)
    client.wait_model_ready()
    client.drive(60)
    status = client.fresh_status()
    assert status["learned_since_snapshot"] == 0 and status["snapshots"] >= 59
    os.killpg(model.proc.pid, signal.SIGKILL)
    model.proc.wait(10)
    restarted = start_model(*params, name="restarted")
    assert restarted.wait_for_output("resumed from snapshot", 10)
    client.status.clear()
    assert client.fresh_status()["node_counts"] == status["node_counts"]


def test_bad_frames_are_rejected_counted_and_never_learned(client, start_model):
    from pushlearn_models.conversions import world_to_msg
    from pushlearn_models.core.state import ObjectState, WorldState

    start_model("model:=gating")
    client.wait(lambda: client.status, what="the model's status")
    client.wait(lambda: client.world_pub.get_subscription_count() > 0, what="the model")
    objects = (ObjectState("actuator", 0, 0, (0.025,) * 3, 0.0, 0.0),
               ObjectState("blue", 1, 1, (0.5, 0.1, 0.1), 0.0, 0.25))
    good = world_to_msg(WorldState(frame=0, run=1, objects=objects))
    nan = world_to_msg(WorldState(frame=1, run=1, objects=objects))
    nan.models[1].pose.position.x = math.nan
    twins = world_to_msg(WorldState(frame=1, run=1, objects=objects))
    twins.models[1].id = 0
    empty = world_to_msg(WorldState(frame=1, run=1, objects=()))
    huge = world_to_msg(WorldState(frame=1, run=1, objects=objects))
    huge.models[0].pose.position.y = 1e9
    for msg in (good, good, nan, twins, empty, huge):
        client.world_pub.publish(msg)
    client.wait(lambda: client.status[-1]["frames"] >= 6, what="six frames at the model")
    status = client.fresh_status()
    assert status["rejected"] == 5 and status["learned"] == 0
