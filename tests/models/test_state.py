"""World-state values of the learning core (thesis §4.1): copies at another pose."""

import dataclasses

import pytest
from pushlearn_models.core.state import SHAPE_BOX, ObjectState

BLOCK = ObjectState("blue", 1, SHAPE_BOX, (0.5, 0.1, 0.1), 0.1, 0.25, 0.3, 0.4, -0.5, 0.6)


def test_with_motion_equals_the_constructed_state():
    moved = BLOCK.with_motion(1.0, 2.0, -0.5, 0.01, 0.02, 0.03)
    expected = ObjectState("blue", 1, SHAPE_BOX, (0.5, 0.1, 0.1), 1.0, 2.0, -0.5, 0.01, 0.02,
                           0.03)
    assert moved == expected and hash(moved) == hash(expected)
    assert dataclasses.astuple(moved) == dataclasses.astuple(expected)
    assert BLOCK.x == 0.1 and BLOCK.vx == 0.4  # the original is unchanged
    with pytest.raises(dataclasses.FrozenInstanceError):
        moved.x = 0.0


def test_moved_keeps_the_velocities():
    moved = BLOCK.moved(-1.0, 0.5, 3.0)
    assert (moved.x, moved.y, moved.yaw) == (-1.0, 0.5, 3.0)
    assert (moved.vx, moved.vy, moved.wz) == (0.4, -0.5, 0.6)
    assert (moved.name, moved.id, moved.shape, moved.scale, moved.is_static) == \
        ("blue", 1, SHAPE_BOX, (0.5, 0.1, 0.1), False)
