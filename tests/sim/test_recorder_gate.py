"""RecorderGate: lock-step waits for the recorder's acknowledgement of the current frame,
and goes on without a recorder when none is matched."""

from dataclasses import dataclass

import pytest
from pushlearn_sim.recorder_gate import RecorderGate

from pushlearn_msgs.msg import RecorderProgress


@dataclass
class _World:
    run: int = 0
    frame: int = 0


class _Subscription:
    def __init__(self):
        self.publishers = 1

    def get_publisher_count(self):
        return self.publishers


class _Logger:
    def __init__(self):
        self.warnings = []

    def warning(self, text):
        self.warnings.append(text)


class _Node:
    def __init__(self):
        self.world, self.subscription, self.logger = _World(), _Subscription(), _Logger()

    def create_subscription(self, msg_type, topic, callback, qos):
        assert msg_type is RecorderProgress and topic == "recorder_progress"
        return self.subscription

    def get_logger(self):
        return self.logger


def _gate(enabled=True, window=1):
    node, steps = _Node(), []

    def step(velocity):
        steps.append((node.world.frame, velocity))
        node.world.frame += 1

    return node, RecorderGate(node, enabled, step, window), steps


def test_window_1_waits_until_the_recorder_has_the_frame():
    node, gate, steps = _gate()
    node.world.frame = 5
    assert not gate.allows((0.0, 0.5))  # nothing recorded yet
    gate.on_progress(RecorderProgress(run=0, frame=4))  # a frame the gate never left
    assert steps == [] and gate.held == (0.0, 0.5)
    gate.on_progress(RecorderProgress(run=0, frame=5))
    assert steps == [(5, (0.0, 0.5))] and gate.held is None
    gate.on_progress(RecorderProgress(run=0, frame=6))  # recorded before its command came
    assert gate.allows((0.1, 0.0))  # step at once (sim_node then steps)
    node.world.frame = 7
    assert not gate.allows((0.0, 0.5))  # frame 7 is not recorded yet


def test_the_recorder_may_lag_less_than_the_window_across_resets():
    node, gate, steps = _gate(window=3)
    for frame in (0, 1):  # positions 0 and 1, nothing recorded: within the window
        node.world.frame = frame
        assert gate.allows((0.0, 0.5))
    node.world.run, node.world.frame = 1, 0  # a reset: positions go on (2)
    assert not gate.allows((0.0, 0.5))  # 3 frames ahead of the recorder
    gate.on_progress(RecorderProgress(run=0, frame=0))  # now 2 ahead: the held one steps
    assert steps == [(0, (0.0, 0.5))] and node.world.frame == 1
    with pytest.raises(ValueError):
        RecorderGate(node, True, lambda v: None, window=0)


def test_without_a_recorder_it_steps_and_counts_once_one_was_seen():
    node, gate, steps = _gate()
    node.subscription.publishers = 0
    assert gate.allows((0.0, 0.5)) and gate.unrecorded == 0  # none started yet: no count
    node.subscription.publishers = 1
    assert not gate.allows((0.0, 0.5))
    node.subscription.publishers = 0  # the recorder died while the command was held
    gate.release()
    assert steps == [(0, (0.0, 0.5))] and gate.unrecorded == 1
    assert gate.allows((0.0, 0.5)) and gate.unrecorded == 2
    assert any("stepping without it" in w for w in node.logger.warnings)


def test_disabled_gate_never_holds_and_a_reset_drops_the_held_command():
    node, gate, steps = _gate(enabled=False)
    assert gate.allows((0.0, 0.5)) and gate.subscription is None
    node, gate, steps = _gate()
    assert not gate.allows((0.0, 0.5))
    gate.drop()
    gate.on_progress(RecorderProgress(run=0, frame=0))
    assert steps == []
