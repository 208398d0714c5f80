"""Snapshots -> pushlearn_msgs/WorldState, serialized world states, clock, commands, markers."""

import math
import struct

import pytest
from pushlearn_common.cdr import WorldStateEncoder, decode_actuator_command, encode_clock
from pushlearn_sim.conversions import (
    WorldStateBuilder,
    snapshot_to_world_state,
    stamp_from_seconds,
)
from pushlearn_sim.markers import SceneMarkers
from pushlearn_sim.physics import World, load_scenario
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from visualization_msgs.msg import Marker

from pushlearn_msgs.msg import ActuatorCommand, ModelState, WorldState


@pytest.fixture(scope="module")
def pushing_snapshots():
    """Snapshots of the two-block world during a push that turns the blue block."""
    with World(load_scenario("two_blocks")) as world:
        world.set_pose("actuator", 0.1, 0.0)
        world.reset()
        world.set_pose("actuator", 0.1, 0.0)
        snapshots = []
        for _ in range(60):
            world.step(0.0, 0.5)
            snapshots.append(world.snapshot())
        return snapshots


def test_world_state_message_holds_every_object(pushing_snapshots):
    snapshot = pushing_snapshots[-1]
    msg = snapshot_to_world_state(snapshot)
    assert (msg.frame, msg.run, msg.header.frame_id) == (60, 1, "world")
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (0, 600_000_000)
    assert [m.name for m in msg.models] == ["actuator", "blue", "red"]
    actuator, blue, red = msg.models
    assert (actuator.id, actuator.shape, actuator.scale.x) == (0, ModelState.SHAPE_SPHERE, 0.025)
    assert (blue.id, blue.shape) == (1, ModelState.SHAPE_BOX)
    assert (red.scale.x, red.scale.y, red.scale.z) == (0.3, 0.3, 0.1)
    i = snapshot.index("blue")
    assert blue.pose.position.y == snapshot.positions[i][1]
    assert blue.pose.orientation.z == snapshot.orientations[i][2]
    assert blue.lin_vel.y == snapshot.linear_velocities[i][1]
    assert blue.ang_vel.z == snapshot.angular_velocities[i][2]
    assert actuator.pose.position.y == pytest.approx(0.3)
    (contact,) = msg.contacts
    assert (contact.object_a, contact.object_b) == ("actuator", "blue")
    assert contact.normal_force == snapshot.contacts[0].normal_force > 0


def test_pose_rounding_to_three_decimals(pushing_snapshots):
    snapshot = pushing_snapshots[-1]
    msg = snapshot_to_world_state(snapshot, pose_decimals=3)
    blue = msg.models[snapshot.index("blue")]
    i = snapshot.index("blue")
    assert blue.pose.position.x == round(snapshot.positions[i][0], 3)
    assert blue.pose.orientation.z == round(snapshot.orientations[i][2], 3)
    assert blue.lin_vel.x == snapshot.linear_velocities[i][0]  # velocities stay unrounded
    for bad in (-1, 2.5, True):
        with pytest.raises(ValueError, match="pose_decimals must be an integer"):
            WorldStateBuilder(snapshot.objects, pose_decimals=bad)
        with pytest.raises(ValueError, match="pose_decimals must be an integer"):
            WorldStateEncoder(snapshot.objects, pose_decimals=bad)


def test_stamp_from_seconds():
    stamp = stamp_from_seconds(12.345)
    assert (stamp.sec, stamp.nanosec) == (12, 345_000_000)
    assert stamp_from_seconds(0.999_999_999_9).sec == 1


@pytest.mark.parametrize("decimals", [None, 3])
def test_serialized_world_state_equals_the_message(pushing_snapshots, decimals):
    encoder = WorldStateEncoder(pushing_snapshots[0].objects, decimals)
    builder = WorldStateBuilder(pushing_snapshots[0].objects, decimals)
    with_contacts = 0
    for snapshot in pushing_snapshots:
        decoded = deserialize_message(encoder.encode(snapshot), WorldState)
        assert decoded == builder.build(snapshot)
        with_contacts += bool(snapshot.contacts)
    assert with_contacts > 10


def test_serialized_frame_sits_at_frame_offset(pushing_snapshots):
    snapshot = pushing_snapshots[7]
    data = WorldStateEncoder(snapshot.objects).encode(snapshot)
    assert struct.unpack_from("<Q", data, WorldStateEncoder(()).frame_offset) == (8,)


def test_encoder_refuses_snapshots_of_another_world(pushing_snapshots):
    encoder = WorldStateEncoder(load_scenario("thesis").objects)
    with pytest.raises(ValueError, match="other objects"):
        encoder.encode(pushing_snapshots[0])


def test_clock_encoding():
    decoded = deserialize_message(encode_clock(3.25), Clock)
    assert (decoded.clock.sec, decoded.clock.nanosec) == (3, 250_000_000)


@pytest.mark.parametrize("frame_id", ["", "w", "world", "a_longer_frame_id"])
def test_actuator_command_decoding(frame_id):
    msg = ActuatorCommand(cmd=ActuatorCommand.MOVE, frame=2**40 + 3)
    msg.header.frame_id = frame_id
    msg.direction.x, msg.direction.y, msg.direction.z = -0.25, 0.5, 9.0
    assert decode_actuator_command(serialize_message(msg)) == (1, -0.25, 0.5, 2**40 + 3)
    msg.direction.x = math.nan
    assert math.isnan(decode_actuator_command(serialize_message(msg))[1])


@pytest.mark.parametrize("data", [b"", b"\x00\x00\x00\x00" + bytes(40), bytes(15),
                                  serialize_message(ActuatorCommand())[:-4]])
def test_malformed_commands_are_value_errors(data):
    with pytest.raises(ValueError):
        decode_actuator_command(data)


def test_scene_markers(pushing_snapshots):
    snapshot = pushing_snapshots[-1]
    markers = SceneMarkers(snapshot.objects).build(snapshot).markers
    assert [(m.ns, m.id, m.text) for m in markers] == [
        ("objects", 0, "actuator"), ("objects", 1, "blue"), ("objects", 2, "red")]
    actuator, blue, red = markers
    assert actuator.type == Marker.SPHERE and actuator.scale.x == pytest.approx(0.05)
    assert blue.type == Marker.CUBE and (blue.scale.x, blue.scale.y, blue.scale.z) == (
        0.5, 0.1, 0.1)
    assert blue.header.frame_id == "world" and blue.header.stamp.nanosec == 600_000_000
    assert blue.pose.position.y == snapshot.positions[1][1]
    assert (blue.color.b, blue.color.a) == (0.9, 1.0)
