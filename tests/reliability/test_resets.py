"""Resets are not interactions (issue 6, "Faults"; thesis §5.2.1: every run starts from a
reset world). A stream holding a reset (new run id), a restarted frame counter and a
teleport (``set_pose`` within a run) must train exactly the same model as the same runs fed
one by one. The stream goes through ``FrameStream`` the way the model node feeds its model
(NEW_EPISODE -> reset_episode, CONTINUE -> learn); the runs come from the physics core."""

import numpy as np
import pytest
from model_state import assert_same_state, states_differ
from pushlearn_models.core.registry import create_model
from pushlearn_models.core.state import Action
from pushlearn_models.evaluation.inprocess import make_world, world_state
from pushlearn_models.frame_stream import FrameStream, Verdict

PUSH = Action(0.0, 0.5)
SIDE_PUSH = Action(0.1, 0.45)
FRAMES = 45


def push_frames(world, action, frames):
    """States after ``frames`` steps of ``action`` (not including the current one)."""
    states = []
    for _ in range(frames):
        world.step(action.vx, action.vy)
        states.append(world_state(world))
    return states


def segments_with_resets():
    """Four runs as (action, states) segments, each state directly following the one before
    it within a segment, and the stream that concatenates them: a reset between 1 and 2, a
    teleport of the block between 2 and 3 (same run, consecutive frame numbers), a frame
    counter restarted with the same run id between 3 and 4 (a second world whose run id was
    brought to the same value)."""
    world = make_world("thesis")
    twin = make_world("thesis")
    try:
        first = [world_state(world), *push_frames(world, PUSH, FRAMES)]
        world.reset()
        world.set_pose("actuator", 0.1, 0.0)
        second = [world_state(world), *push_frames(world, SIDE_PUSH, FRAMES)]
        world.set_pose("blue", -0.3, 0.6)  # a jump no push could cause
        third = push_frames(world, PUSH, FRAMES)
        twin.reset()  # run id 1 like `world`, frame counter back at 0
        twin.set_pose("actuator", -0.12, 0.0)
        fourth = [world_state(twin), *push_frames(twin, PUSH, FRAMES)]
    finally:
        world.close()
        twin.close()
    assert third[0].frame == second[-1].frame + 1 and third[0].run == second[-1].run
    assert fourth[0].run == third[-1].run and fourth[0].frame == 0
    return [(PUSH, first), (SIDE_PUSH, second), (PUSH, third), (PUSH, fourth)]


def feed_like_the_model_node(model, stream):
    """``stream``: (state, action applied to it) pairs. Returns the verdicts."""
    frames = FrameStream()
    previous, verdicts = None, []
    for state, action in stream:
        decision = frames.classify(state)
        verdicts.append(decision.verdict)
        assert decision.verdict in (Verdict.CONTINUE, Verdict.NEW_EPISODE), decision
        if decision.verdict is Verdict.NEW_EPISODE:
            model.reset_episode()
        else:
            model.learn(previous[0], previous[1], state)
        frames.accept(state)
        previous = (state, action)
    return verdicts


def feed_separately(model, segments):
    for action, states in segments:
        model.reset_episode()
        for before, after in zip(states, states[1:], strict=False):
            model.learn(before, action, after)


@pytest.fixture(scope="module")
def segments():
    return segments_with_resets()


@pytest.mark.parametrize("kind", ["gating", "interaction"])
def test_stream_with_resets_trains_the_same_model_as_separate_runs(segments, kind):
    stream = [(state, action) for action, states in segments for state in states]
    streamed, separate = create_model(kind), create_model(kind)
    verdicts = feed_like_the_model_node(streamed, stream)
    feed_separately(separate, segments)

    starts = [i for i, v in enumerate(verdicts) if v is Verdict.NEW_EPISODE]
    lengths = [len(states) for _, states in segments]
    assert starts == [0, *np.cumsum(lengths)[:-1].tolist()]  # reset, teleport, restart
    assert sum(streamed.node_counts().values()) > 0
    assert streamed.node_counts() == separate.node_counts()
    assert_same_state(streamed.state_dict(), separate.state_dict())
    probe = segments[1][1][10]
    assert streamed.predict(probe, SIDE_PUSH) == separate.predict(probe, SIDE_PUSH)


def test_learning_the_teleport_would_change_the_model(segments):
    """The comparison above can fail: a model that learns the teleport as a push (the jump
    passes ``is_continuation``) ends up different."""
    naive, separate = create_model("gating"), create_model("gating")
    (_, second), (_, third) = segments[1], segments[2]
    feed_separately(separate, segments)
    feed_separately(naive, [*segments[:2], (PUSH, [second[-1], third[0]]), *segments[2:]])
    assert states_differ(naive.state_dict(), separate.state_dict())
