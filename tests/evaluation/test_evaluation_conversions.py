"""ROS message <-> core value conversions and the frames they refuse."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pushlearn_models.conversions import (
    InvalidMessageError,
    action_from_msg,
    action_to_msg,
    quaternion_to_yaw,
    world_from_msg,
    world_to_msg,
    yaw_to_quaternion,
)
from pushlearn_models.core.state import SHAPE_BOX, SHAPE_SPHERE, Action, ObjectState, WorldState

from pushlearn_msgs.msg import ActuatorCommand, ModelState
from pushlearn_msgs.msg import WorldState as WorldStateMsg


def _world():
    return WorldState(frame=42, run=3, time=1.25, objects=(
        ObjectState("actuator", 0, SHAPE_SPHERE, (0.025,) * 3, 0.1, -0.2, 0.0, 0.0, 0.5),
        ObjectState("blue_block", 1, SHAPE_BOX, (0.5, 0.1, 0.1), 0.0, 0.25, -2.5, 0.01, 0.02,
                    0.3),
    ))


def test_world_state_round_trip_keeps_every_core_field():
    world = _world()
    back = world_from_msg(world_to_msg(world))
    assert back.frame == 42 and back.run == 3 and back.time == pytest.approx(1.25)
    for a, b in zip(world.objects, back.objects, strict=True):
        assert (a.name, a.id, a.shape, a.is_static) == (b.name, b.id, b.shape, b.is_static)
        assert b.scale == pytest.approx(a.scale)
        assert (b.x, b.y, b.yaw, b.vx, b.vy, b.wz) == pytest.approx((a.x, a.y, a.yaw, a.vx,
                                                                      a.vy, a.wz))
    msg = world_to_msg(world)
    assert msg.header.frame_id == "world"
    assert msg.models[1].pose.position.z == pytest.approx(0.05)


def test_quaternion_to_yaw_known_values():
    assert quaternion_to_yaw(0, 0, 0, 1) == pytest.approx(0.0)
    assert quaternion_to_yaw(0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)) == \
        pytest.approx(math.pi / 2)
    assert quaternion_to_yaw(*yaw_to_quaternion(3.0)) == pytest.approx(3.0)
    # non-normalised input is normalised first
    assert quaternion_to_yaw(0, 0, 2.0, 2.0) == pytest.approx(math.pi / 2)
    # ... with a norm that neither overflows nor underflows
    assert quaternion_to_yaw(0, 0, 1e200, 1e200) == pytest.approx(math.pi / 2)
    assert quaternion_to_yaw(0, 0, 1e-200, 1e-200) == pytest.approx(math.pi / 2)
    with pytest.raises(InvalidMessageError, match="not a rotation"):
        quaternion_to_yaw(0, 0, 0, 0)


def test_action_round_trip_and_bad_commands():
    msg = action_to_msg(Action(0.0, 0.5), frame=17)
    assert msg.frame == 17 and msg.cmd == ActuatorCommand.MOVE
    assert action_from_msg(msg) == Action(0.0, 0.5, 1)
    msg.cmd = 9
    with pytest.raises(InvalidMessageError, match="unknown actuator command 9"):
        action_from_msg(msg)
    msg.cmd = 1
    msg.direction.x = math.nan
    with pytest.raises(InvalidMessageError,
                       match=r"direction.x must be in \[-1000, 1000\] m/s, got nan"):
        action_from_msg(msg)


def _msg_with(**changes):
    msg = world_to_msg(_world())
    for path, value in changes.items():
        target = msg
        *parts, last = path.split("__")
        for part in parts:
            target = target.models[int(part[1:])] if part.startswith("m") else \
                getattr(target, part)
        setattr(target, last, value)
    return msg


@pytest.mark.parametrize("changes, reason", [
    ({"m1__pose__position__x": math.inf}, r"position.x must be in \[-10, 10\] m, got inf"),
    ({"m0__lin_vel__y": math.nan}, r"lin_vel.y must be in \[-100, 100\] m/s, got nan"),
    ({"m1__pose__position__y": 1e9}, r"position.y must be in \[-10, 10\] m, got 1e\+09"),
    ({"m1__pose__position__x": -10.5}, r"position.x must be in \[-10, 10\] m, got -10.5"),
    ({"m0__ang_vel__z": 1e4}, r"ang_vel.z must be in \[-1000, 1000\] rad/s, got 10000"),
    ({"m1__id": 0}, "duplicate object ids"),
    ({"m1__name": "actuator"}, "duplicate object names"),
    ({"m1__shape": 7}, "unknown shape 7"),
    ({"m1__scale__x": -0.5}, r"'blue_block' scale.x must be in \[0.001, 10\] m, got -0.5"),
    ({"m1__pose__orientation__z": math.nan}, r"'blue_block' orientation must be 4 finite"),
    ({"m1__pose__orientation__w": 0.0, "m1__pose__orientation__z": 0.0}, "not a rotation"),
])
def test_corrupted_world_states_are_rejected_with_a_reason(changes, reason):
    with pytest.raises(InvalidMessageError, match=reason):
        world_from_msg(_msg_with(**changes))


def test_empty_world_state_is_rejected():
    with pytest.raises(InvalidMessageError, match="without objects"):
        world_from_msg(WorldStateMsg())
    assert isinstance(InvalidMessageError("x"), ValueError)
    assert ModelState.SHAPE_BOX == SHAPE_BOX


FIELDS = ("pose.position.x", "pose.position.y", "pose.orientation.z", "pose.orientation.w",
          "lin_vel.x", "ang_vel.z", "scale.x", "scale.y")


@settings(max_examples=200, deadline=None)
@given(index=st.integers(0, 1), field=st.sampled_from(FIELDS),
       value=st.floats(allow_nan=True, allow_infinity=True), shape=st.integers(0, 255),
       oid=st.integers(0, 3))
def test_any_corrupted_field_gives_a_clean_world_or_a_reason(index, field, value, shape, oid):
    msg = world_to_msg(_world())
    model = msg.models[index]
    target = model
    *parts, last = field.split(".")
    for part in parts:
        target = getattr(target, part)
    setattr(target, last, value)
    model.shape = shape
    model.id = oid
    try:
        world = world_from_msg(msg)
    except InvalidMessageError as err:
        assert str(err)
        return
    for o in world.objects:  # the bounds of pushlearn_common.plausibility
        assert abs(o.x) <= 10.0 and abs(o.y) <= 10.0 and abs(o.yaw) <= math.pi
        assert abs(o.vx) <= 100.0 and abs(o.vy) <= 100.0 and abs(o.wz) <= 1000.0
        assert all(0.001 <= s <= 10.0 for s in o.scale)
    assert len({o.id for o in world.objects}) == 2
    assert all(o.shape in (SHAPE_SPHERE, SHAPE_BOX) for o in world.objects)
