"""A model node learns only what the simulator applied (issue 13, cases 1-3), over DDS against
real simulator and model node processes.

Each fault is run against a control in the same test (same machine, the same model node
reset to a fresh model in between, the simulator started afresh so that both run at the same
simulated times): the standard open-loop prediction of the centre push (``centre_push``)
after the faulty training must be bit-identical to the one after the control training, or
the fault is refused with a clear message; no node prints a traceback.

- Case 1: the model node stopped (SIGSTOP) for longer than the simulator's command_timeout
  during a 150-frame training push: the simulator waits for it (its publisher stays
  matched) instead of stepping the awaited frames with zero velocity.
- Case 2: GRAB / RELEASE answered on the topic by another controller are not learned (the
  simulator reports them UNSUPPORTED); start_run refuses them.
- Case 3: MOVE (0, 999) m/s is capped to exactly (0, 0.5) m/s by the simulator and learned
  with the capped velocity.
"""

import os
import signal
import time

from centre_push import (
    TRAINING_FRAMES,
    assert_no_traceback,
    reset_world,
    restart_simulator,
    simulated_time,
    standard_prediction,
    train_centre_push,
)
from std_srvs.srv import Trigger

from pushlearn_msgs.msg import ActuatorCommand, WorldState
from pushlearn_msgs.srv import StartRun

pytest_plugins = ("node_fixtures",)

STALL = 3.0  # s the model node is stopped: three times the simulator's command_timeout (1 s)
# A model node that takes at least 20 ms a frame (150 frames: >= 3 s), so that the stop comes
# within the run. The stop used to follow this client's 50th command of the run, but under
# load this client was ~100 commands behind and the whole run had passed.
SLOW_MODEL = ("processing_delay:=0.02", "frame_budget:=0.0")
WAITED = "has waited"  # the simulator's warning that a matched controller is silent


def fresh_model(client):
    assert client.call("reset_model", Trigger.Request()).success


def control_prediction(client):
    """The standard prediction of a fresh model after a plain 150-frame training push, the
    frames it learned, its node counts and the simulated time the push started at."""
    fresh_model(client)
    learned = settled_status(client)["learned"]
    start = train_centre_push(client)
    status = settled_status(client)
    return (standard_prediction(client), status["learned"] - learned, status["node_counts"],
            start)


def control_then_fault_graph(client, sim, start_model, start_process, *params):
    """A gating model node (with ``params``); the control (``control_prediction``) in a
    simulator started afresh; then another fresh simulator and a fresh model for the fault.
    (model process, simulator process, control)."""
    model = start_model("model:=gating", *params)
    client.wait_model_ready()
    sim = restart_simulator(client, sim, start_process)
    control = control_prediction(client)
    sim = restart_simulator(client, sim, start_process)
    fresh_model(client)
    return model, sim, control


def settled_status(client):
    """A model_status that reports the simulator's newest frame."""
    client.wait(lambda: client.status and client.status[-1]["frame"] == client.world_frame()
                and client.status[-1]["run"] == client.worlds[-1].run,
                what="the model node at the newest frame")
    return client.status[-1]


def test_a_model_node_stopped_longer_than_command_timeout_learns_what_it_would_have(
        client, sim, start_model, start_process):
    model, sim, (control, control_learned, control_counts, control_start) = \
        control_then_fault_graph(client, sim, start_model, start_process, *SLOW_MODEL)
    run = reset_world(client)
    assert simulated_time(client.worlds[-1]) == control_start
    client.destroy_command_publisher()  # the model node is the only controller
    learned = settled_status(client)["learned"]
    sent = len(client.commands)
    waits_before = len(waited_lines(sim))
    answer = client.start_run(TRAINING_FRAMES)  # answered after the run's first command
    assert answer.success, answer.message
    os.killpg(model.proc.pid, signal.SIGSTOP)
    stopped = time.monotonic()
    try:
        # command_timeout (1 s) after the frame it waits at, the simulator names it (30 s:
        # generous for a loaded machine); the fault itself is a stopped process for STALL s
        client.wait(lambda: len(waited_lines(sim)) > waits_before, timeout=30,
                    what="the simulator's warning that the model node is silent")
        line = waited_lines(sim)[waits_before]
        time.sleep(max(0.0, STALL - (time.monotonic() - stopped)))
    finally:
        os.killpg(model.proc.pid, signal.SIGCONT)
    waiting_at = int(line.split(f"{WAITED} ")[0].split("frame ")[-1].split()[0])
    client.wait(lambda: len(client.commands) >= sent + TRAINING_FRAMES,
                what="the rest of the run after the stall")
    first = client.commands[sent].frame
    assert first < waiting_at < first + TRAINING_FRAMES, (first, line)  # stopped within the run
    assert "publishers /model are matched" in line, line
    client.wait(lambda: client.world_frame() == first + TRAINING_FRAMES, what="the run's end")
    # the simulator waited at that frame: the model's command, not a timeout, stepped it
    assert [w.applied_status for w in client.worlds
            if (w.run, w.frame) == (run, waiting_at + 1)] == [WorldState.APPLIED_ANSWERED]
    status = settled_status(client)
    assert status["not_applied"] == 0 and status["learned"] - learned == control_learned
    assert status["node_counts"] == control_counts

    assert standard_prediction(client) == control
    assert "stepping with zero velocity" not in sim.output(), sim.output()
    assert_no_traceback(sim, model)


def waited_lines(sim):
    """The simulator's warnings that a frame has waited for a matched, silent controller."""
    return [x for x in sim.output().splitlines() if WAITED in x and "matched but silent" in x]


def answer_on_the_topic(client, frames, cmd, velocity=(0.0, 0.5)):
    """Answer ``frames`` frames from a reset world as another controller, with ``cmd``."""
    reset_world(client)
    for _ in range(frames):
        frame = client.world_frame()
        client.command(frame, velocity, cmd)
        client.wait(lambda f=frame: client.world_frame() > f, what=f"the frame after {frame}")


def test_grab_and_release_are_refused_by_start_run_and_never_learned_from_the_topic(
        client, sim, start_model, start_process):
    model, sim, (control, _, _, control_start) = \
        control_then_fault_graph(client, sim, start_model, start_process)
    for cmd, name in ((ActuatorCommand.GRAB, "GRAB"), (ActuatorCommand.RELEASE, "RELEASE")):
        status = client.fresh_status()
        request = StartRun.Request(mode=StartRun.Request.MODE_TRAIN, cmd=cmd, frames=10,
                                   run=status["run"], frame=status["frame"])
        request.direction.y = 0.5
        refused = client.call("start_run", request)
        assert not refused.success
        assert refused.message == (f"run refused: cmd {cmd} ({name}) is not supported by the "
                                   "simulator (only NOTHING=0 and MOVE=1)")
    # the model node is in training mode from here on
    assert train_centre_push(client) == control_start
    learned = settled_status(client)["learned"]
    answer_on_the_topic(client, TRAINING_FRAMES, ActuatorCommand.GRAB)
    answer_on_the_topic(client, 50, ActuatorCommand.RELEASE)
    status = settled_status(client)
    assert status["learned"] == learned and status["not_applied"] == TRAINING_FRAMES + 50
    assert client.worlds[-1].applied_status == client.worlds[-1].APPLIED_UNSUPPORTED

    assert standard_prediction(client) == control
    assert_no_traceback(sim, model)


def test_a_capped_move_is_learned_with_the_capped_velocity(client, sim, start_model,
                                                          start_process):
    model, sim, (control, control_learned, control_counts, control_start) = \
        control_then_fault_graph(client, sim, start_model, start_process)
    learned = settled_status(client)["learned"]
    assert train_centre_push(client, velocity=(0.0, 999.0)) == control_start
    status = settled_status(client)
    assert status["capped"] == TRAINING_FRAMES
    assert status["learned"] - learned == control_learned
    assert status["node_counts"] == control_counts
    last = client.worlds[-1]
    assert (last.applied_status, last.applied_velocity.x, last.applied_velocity.y) == \
        (last.APPLIED_CAPPED, 0.0, 0.5)

    assert standard_prediction(client) == control
    assert_no_traceback(sim, model)
