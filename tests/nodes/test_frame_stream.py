"""FrameStream: which world states the model node may learn from (thesis §3.1; issue: resets
are not interactions)."""

import math

import pytest
from pushlearn_models.core.state import ObjectState, WorldState
from pushlearn_models.frame_stream import FrameStream, JumpLimits, Verdict, largest_jump


def world(frame, run=0, actuator=(0.0, 0.0), block=(0.0, 0.25, 0.0)):
    return WorldState(frame=frame, run=run, objects=(
        ObjectState("actuator", 0, 0, (0.025,) * 3, *actuator),
        ObjectState("blue", 1, 1, (0.5, 0.1, 0.1), *block)))


def stream_at(w):
    stream = FrameStream()
    stream.accept(w)
    return stream


def test_first_frame_starts_an_episode():
    assert FrameStream().classify(world(0)).verdict is Verdict.NEW_EPISODE


def test_next_frame_with_a_push_sized_step_continues():
    stream = stream_at(world(4, actuator=(0.0, 0.020)))
    assert stream.classify(world(5, actuator=(0.0, 0.025))).verdict is Verdict.CONTINUE


def test_new_run_id_and_restarted_counter_start_an_episode():
    stream = stream_at(world(149, run=3))
    assert stream.classify(world(0, run=4)).verdict is Verdict.NEW_EPISODE
    assert stream.classify(world(0, run=3)).verdict is Verdict.NEW_EPISODE


def test_identical_copy_is_rejected_and_a_republished_frame_replaces():
    stream = stream_at(world(0, run=2))
    assert stream.classify(world(0, run=2)).verdict is Verdict.REJECT
    decision = stream.classify(world(0, run=2, actuator=(0.1, 0.0)))
    assert decision.verdict is Verdict.REPLACE


def test_older_frame_is_rejected_and_a_gap_starts_an_episode():
    stream = stream_at(world(10))
    decision = stream.classify(world(7))
    assert decision.verdict is Verdict.REJECT and "older" in decision.reason
    decision = stream.classify(world(13))
    assert decision.verdict is Verdict.NEW_EPISODE and "11..12" in decision.reason


def test_teleport_within_a_run_starts_an_episode():
    stream = stream_at(world(20, actuator=(0.0, 0.1)))
    decision = stream.classify(world(21, actuator=(0.3, 0.0)))
    assert decision.verdict is Verdict.NEW_EPISODE and "'actuator' jumped" in decision.reason
    turned = stream.classify(world(21, actuator=(0.0, 0.1), block=(0.0, 0.25, 1.0)))
    assert turned.verdict is Verdict.NEW_EPISODE and "'blue'" in turned.reason


def test_largest_jump_wraps_yaw_and_counts_missing_objects():
    a = world(0, block=(0.0, 0.25, math.pi - 0.01))
    b = world(1, block=(0.0, 0.25, -math.pi + 0.01))
    name, moved, turned = largest_jump(a, b)
    assert name == "blue" and moved == pytest.approx(0.0) and turned == pytest.approx(0.02)
    lonely = WorldState(frame=1, objects=(a.objects[0],))
    assert largest_jump(a, lonely)[1] == math.inf


def test_jump_limits_must_be_positive():
    with pytest.raises(ValueError):
        JumpLimits(max_translation=0.0)
