"""Reading recorded world states and commands straight from their bytes (evaluation.cdr_decode)
gives the core values of rclpy's deserialisation."""

import math

import pytest
from evaluation_helpers import actuator, block, world
from pushlearn_models.conversions import (
    InvalidMessageError,
    action_from_msg,
    action_to_msg,
    world_from_msg,
    world_to_msg,
)
from pushlearn_models.core.state import Action
from pushlearn_models.evaluation.cdr_decode import decode_actuator_command, decode_world_state
from rclpy.serialization import deserialize_message, serialize_message

from pushlearn_msgs.msg import ActuatorCommand, Contact, WorldState


def _message(frame_id="world", names=("actuator", "blue"), contacts=0):
    objects = [actuator(0.123456789, -0.5), block(0.2, 0.25, yaw=-2.5, name=names[1])]
    msg = world_to_msg(world(987654321, *objects, run=77), frame_id=frame_id)
    msg.models[0].name = names[0]
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345678901
    msg.models[1].lin_vel.x, msg.models[1].lin_vel.y = 0.31, -0.02
    msg.models[1].ang_vel.z = 1.5
    msg.models[1].is_static = True
    for i in range(contacts):
        msg.contacts.append(Contact(object_a="actuator", object_b=names[1],
                                    normal_force=float(i + 1), distance=-1e-4))
    return msg


@pytest.mark.parametrize("frame_id", ["", "w", "world", "worldx", "map_with_a_long_name"])
@pytest.mark.parametrize("names", [("actuator", "blue"), ("a", "red_block_7"),
                                   ("actuator", "blü")])
@pytest.mark.parametrize("contacts", [0, 2])
def test_world_state_bytes_give_the_deserialised_world(frame_id, names, contacts):
    data = serialize_message(_message(frame_id, names, contacts))
    fast = world_from_msg(decode_world_state(data))
    assert fast == world_from_msg(deserialize_message(data, WorldState))
    assert (fast.frame, fast.run, fast.time) == (987654321, 77, 12 + 1e-9 * 345678901)
    blue = fast.get(names[1])
    assert blue.is_static and blue.wz == 1.5 and blue.yaw == pytest.approx(-2.5)


@pytest.mark.parametrize("frame_id", ["", "world", "odom_frame"])
def test_actuator_command_bytes_give_the_deserialised_action(frame_id):
    msg = action_to_msg(Action(-0.25, 0.5, 1), frame=4242, time=3.5)
    msg.header.frame_id = frame_id
    data = serialize_message(msg)
    fast = decode_actuator_command(data)
    assert action_from_msg(fast) == action_from_msg(deserialize_message(data, ActuatorCommand))
    assert (fast.frame, fast.cmd) == (4242, 1)


def test_what_the_decoders_do_not_read_is_left_to_rclpy():
    data = serialize_message(_message())
    assert decode_world_state(data[:40]) is None  # truncated
    assert decode_world_state(b"\x00\x00" + data[2:]) is None  # big-endian CDR
    assert decode_actuator_command(data[:10]) is None


def test_a_corrupt_frame_is_still_rejected_by_the_conversion():
    msg = _message()
    msg.models[1].pose.position.x = math.nan
    with pytest.raises(InvalidMessageError, match=r"position.x must be in \[-10, 10\] m, got nan"):
        world_from_msg(decode_world_state(serialize_message(msg)))
