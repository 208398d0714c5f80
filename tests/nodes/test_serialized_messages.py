"""The model node's message-free path: serialized world states in, predictions and commands
out (pushlearn_common.cdr through pushlearn_models.conversions) — bytes that rclpy deserializes
into exactly the messages the message path builds (rclpy's own serializer leaves its padding
bytes uninitialised, so bytes are compared through the deserializer)."""

import math
import struct

import pytest
from pushlearn_common.cdr import (
    SHAPE_CODES,
    WorldStateEncoder,
    decode_actuator_command,
    decode_world_layout,
    decode_world_state,
    encode_actuator_command,
    frame_and_run,
)
from pushlearn_models.conversions import (
    InvalidMessageError,
    WorldReader,
    WorldSerializer,
    action_to_msg,
    serialize_action,
    world_from_msg,
    world_from_serialized,
    world_to_msg,
)
from pushlearn_models.core.state import SHAPE_BOX, SHAPE_SPHERE, Action, ObjectState, WorldState
from pushlearn_models.runner_common import WorldSample
from rclpy.serialization import deserialize_message, serialize_message

from pushlearn_models import conversions
from pushlearn_msgs.msg import ActuatorCommand, ModelState
from pushlearn_msgs.msg import WorldState as WorldStateMsg


def _world(frame=7, run=2, time=0.07, block_y=0.25, yaw=0.3, extra=()):
    return WorldState(frame=frame, run=run, time=time, objects=(
        ObjectState("actuator", 0, SHAPE_SPHERE, (0.025,) * 3, 0.0, 0.1, 0.0, 0.0, 0.5),
        ObjectState("blue", 1, SHAPE_BOX, (0.1, 0.2, 0.1), 0.02, block_y, yaw, 0.01, 0.3,
                    -0.4),
        *extra))


def test_shape_codes_are_the_message_constants():
    assert SHAPE_CODES == {"sphere": ModelState.SHAPE_SPHERE, "box": ModelState.SHAPE_BOX}
    assert (SHAPE_SPHERE, SHAPE_BOX) == (ModelState.SHAPE_SPHERE, ModelState.SHAPE_BOX)


@pytest.mark.parametrize("time", [0.0, 0.07, 1.25, 12345.678901234])
def test_serialized_prediction_equals_the_serialized_message(time):
    serializer = WorldSerializer()
    for world in (_world(time=time), _world(frame=8, time=time, block_y=0.3, yaw=-3.1)):
        assert deserialize_message(serializer.serialize(world), WorldStateMsg) == world_to_msg(
            world)


def test_serializer_lays_out_again_when_the_objects_change():
    serializer = WorldSerializer()
    serializer.serialize(_world())
    red = ObjectState("red", 2, SHAPE_BOX, (0.3, 0.3, 0.1), -0.6, 0.35)
    three = _world(extra=(red,))
    assert deserialize_message(serializer.serialize(three), WorldStateMsg) == world_to_msg(
        three)
    assert world_from_serialized(serializer.serialize(three)).names == ("actuator", "blue", "red")


def test_world_read_from_bytes_equals_the_world_read_from_the_message():
    msg = world_to_msg(_world())
    msg.header.frame_id = "a_longer_frame_id"  # the frame id is skipped, whatever its length
    msg.models[1].pose.position.z = 0.123
    back = world_from_serialized(serialize_message(msg))
    assert back == world_from_msg(msg)
    assert (back.frame, back.run, back.time) == (7, 2, pytest.approx(0.07))
    assert back.get("blue").yaw == pytest.approx(0.3)
    assert back.get("blue").wz == pytest.approx(-0.4)


def test_decoding_skips_contacts_and_reads_every_field():
    from pushlearn_sim.physics import World, load_scenario

    with World(load_scenario("thesis")) as world:
        for _ in range(40):
            world.step(0.0, 0.5)
        snapshot = world.snapshot()
        data = WorldStateEncoder(world.objects).encode(snapshot)
    assert snapshot.contacts  # the actuator touches the block
    fields = decode_world_state(data)
    assert (fields.frame, fields.run) == (snapshot.frame, snapshot.run)
    assert fields.sec * 10**9 + fields.nanosec == round(snapshot.time * 1e9)
    for model, spec, row in zip(fields.models, snapshot.objects, snapshot.state, strict=True):
        assert (model.name, model.id, model.is_static) == (spec.name, spec.id, spec.is_static)
        assert model.shape == SHAPE_CODES[spec.shape] and model.scale == spec.scale
        assert model.dynamics == tuple(row)


@pytest.mark.parametrize("frame_id", ["", "world", "a_longer_frame_id"])
def test_frame_and_run_are_read_from_the_head_alone(frame_id):
    msg = world_to_msg(_world(frame=2**40 + 9, run=12))
    msg.header.frame_id = frame_id
    data = serialize_message(msg)
    assert frame_and_run(data) == (2**40 + 9, 12)
    head = WorldStateEncoder((), frame_id=frame_id).frame_offset + 16  # frame, run, count
    assert frame_and_run(data[:head]) == (2**40 + 9, 12)  # the objects are not read
    with pytest.raises(ValueError, match="little-endian"):
        frame_and_run(b"\x00\x00\x00\x00" + data[4:])


def test_a_runner_sample_reads_run_and_frame_and_decodes_the_world_once():
    data = WorldSerializer().serialize(_world(frame=31, run=5))
    sample = WorldSample(data)
    assert (sample.frame, sample.run) == (31, 5)
    assert sample.world == world_from_serialized(data)
    assert sample.world is sample.world


@pytest.mark.parametrize("data", [b"", bytes(15), b"\x00\x00\x00\x00" + bytes(60),
                                  serialize_message(world_to_msg(_world()))[:-5],
                                  serialize_message(world_to_msg(_world()))[:40]])
def test_truncated_or_foreign_bytes_are_value_errors(data):
    with pytest.raises(ValueError) as info:
        world_from_serialized(data)
    assert not isinstance(info.value, InvalidMessageError)


def test_an_absurd_object_count_is_refused_before_reading():
    data = bytearray(serialize_message(world_to_msg(_world())))
    count_at = WorldStateEncoder(()).frame_offset + 12
    assert struct.unpack_from("<I", data, count_at) == (2,)
    struct.pack_into("<I", data, count_at, 2**31)
    with pytest.raises(ValueError, match="cannot fit"):
        decode_world_state(bytes(data))


def test_bad_values_in_bytes_are_invalid_messages_naming_frame_and_run():
    msg = world_to_msg(_world(frame=11, run=4))
    msg.models[1].lin_vel.y = math.nan
    with pytest.raises(InvalidMessageError,
                       match=r"frame 11 of run 4: 'blue' lin_vel.y must be in \[-100, 100\]"):
        world_from_serialized(serialize_message(msg))
    twins = world_to_msg(_world(frame=11, run=4))
    twins.models[1].id = 0
    with pytest.raises(InvalidMessageError, match="duplicate object ids"):
        world_from_serialized(serialize_message(twins))
    with pytest.raises(InvalidMessageError, match="without objects"):
        world_from_serialized(serialize_message(WorldStateMsg()))


@pytest.fixture
def layouts_read(monkeypatch):
    """How often a WorldReader has read a frame's layout (the slow path) so far."""
    calls = []

    def counting(data):
        calls.append(len(data))
        return decode_world_layout(data)

    monkeypatch.setattr(conversions, "decode_world_layout", counting)
    return calls


def _pushed_stream(frames=120):
    """Serialized frames of the actuator pushing the block: velocities, yaw and contacts
    (and with them the message length) change from frame to frame."""
    from pushlearn_sim.physics import World, load_scenario

    with World(load_scenario("thesis")) as world:
        encoder = WorldStateEncoder(world.objects)
        stream = []
        for _ in range(frames):
            world.step(0.0, 0.5)
            stream.append(encoder.encode(world.snapshot()))
    return stream


def test_reader_gives_the_worlds_of_world_from_serialized_reading_one_layout(layouts_read):
    stream = _pushed_stream()
    assert len({len(data) for data in stream}) > 1  # contacts come and go
    reader = WorldReader()
    for data in stream:
        assert reader.read(data) == world_from_serialized(data)
    assert len(layouts_read) == 1
    assert reader.read(stream[-1]).get("blue").vy > 0.1  # the block was pushed


def test_reader_reads_the_layout_again_when_objects_or_frame_id_change(layouts_read):
    red = ObjectState("red", 2, SHAPE_BOX, (0.3, 0.3, 0.1), -0.6, 0.35)
    renamed = ObjectState("green", 2, SHAPE_BOX, (0.3, 0.3, 0.1), -0.6, 0.35)
    resized = ObjectState("green", 2, SHAPE_BOX, (0.3, 0.4, 0.1), -0.6, 0.35)
    worlds = [_world(frame=1), _world(frame=2, extra=(red,)), _world(frame=3, extra=(red,)),
              _world(frame=4, extra=(renamed,)), _world(frame=5, extra=(resized,))]
    messages = [serialize_message(world_to_msg(world)) for world in worlds]
    longer = world_to_msg(_world(frame=6, extra=(resized,)))
    longer.header.frame_id = "a_longer_frame_id"
    messages.append(serialize_message(longer))
    reader = WorldReader()
    for data in messages:
        assert reader.read(data) == world_from_serialized(data)
    # frames 1, 2, 4, 5 and 6 have a layout of their own; frame 3 repeats the one of frame 2
    assert len(layouts_read) == 5


def test_reader_refuses_what_world_from_serialized_refuses_and_keeps_its_layout(layouts_read):
    reader = WorldReader()
    reader.read(serialize_message(world_to_msg(_world(frame=10, run=4))))
    bad = []
    for field, value in (("lin_vel.y", math.nan), ("pose.position.x", 1e6),
                         ("ang_vel.z", -math.inf)):
        msg = world_to_msg(_world(frame=11, run=4))
        group, axis = field.rsplit(".", 1)
        target = msg.models[1]
        for name in group.split("."):
            target = getattr(target, name)
        setattr(target, axis, value)
        bad.append(serialize_message(msg))
    not_a_rotation = world_to_msg(_world(frame=11, run=4))
    orientation = not_a_rotation.models[0].pose.orientation
    orientation.x = orientation.y = orientation.z = orientation.w = 0.0
    bad.append(serialize_message(not_a_rotation))
    twins = world_to_msg(_world(frame=11, run=4))
    twins.models[1].id = 0
    bad.append(serialize_message(twins))  # another layout, refused while it is read
    for data in bad:
        with pytest.raises(InvalidMessageError) as expected:
            world_from_serialized(data)
        with pytest.raises(InvalidMessageError) as got:
            reader.read(data)
        assert str(got.value) == str(expected.value)
        assert str(got.value).startswith("frame 11 of run 4: ")
    good = serialize_message(world_to_msg(_world(frame=12, run=4)))
    assert reader.read(good) == world_from_serialized(good)
    assert len(layouts_read) == 2  # the first frame and the twins; frame 12 fits the first


def test_reader_refuses_truncated_bytes_of_its_layout():
    data = serialize_message(world_to_msg(_world()))
    reader = WorldReader()
    reader.read(data)
    with pytest.raises(ValueError) as info:
        reader.read(data[:-1])  # the length of the contacts is cut
    assert not isinstance(info.value, InvalidMessageError)


@pytest.mark.parametrize("action, frame, time", [
    (Action(0.0, 0.5), 17, 0.17), (Action(-0.25, 0.125, 0), 2**40 + 3, 1e4 + 0.5)])
def test_serialized_command_equals_the_serialized_message(action, frame, time):
    data = serialize_action(action, frame, time)
    assert deserialize_message(data, ActuatorCommand) == action_to_msg(action, frame, time)
    assert decode_actuator_command(data) == (action.cmd, action.vx, action.vy, frame)


def test_command_frame_id_of_any_length():
    for frame_id in ("", "w", "odom", "a_longer_frame_id"):
        msg = ActuatorCommand(cmd=ActuatorCommand.MOVE, frame=5)
        msg.header.frame_id = frame_id
        msg.direction.x, msg.direction.y = 0.5, -0.5
        data = encode_actuator_command(1, 0.5, -0.5, 5, 0.0, frame_id)
        assert deserialize_message(data, ActuatorCommand) == msg
