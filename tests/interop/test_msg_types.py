"""The Cyclone DDS types built from the installed .msg files (msg_types.py) read and write
the bytes rclpy writes and reads, so that the Cyclone test speaks the real wire format."""

from msg_types import dds_type_name, fields_of, idl_struct
from rclpy.serialization import deserialize_message, serialize_message

from pushlearn_msgs.msg import ActuatorCommand, Contact, ModelState, WorldState


def world_state():
    msg = WorldState(frame=12, run=3, applied_status=WorldState.APPLIED_CAPPED, applied_cmd=1)
    msg.header.frame_id = "world"
    msg.header.stamp.sec, msg.header.stamp.nanosec = 7, 250_000_000
    for i, name in enumerate(("actuator", "blue")):
        model = ModelState(name=name, id=i, shape=i, is_static=bool(i))
        model.pose.position.x, model.pose.orientation.w = 0.1 * (i + 1), 1.0
        model.lin_vel.y, model.ang_vel.z = -0.5, 0.25 * i
        msg.models.append(model)
    msg.contacts.append(Contact(object_a="actuator", object_b="blue", normal_force=1.5,
                                distance=-1e-4))
    msg.applied_velocity.x, msg.applied_velocity.y = 0.3, -0.4
    return msg


def test_rclpy_bytes_read_as_cyclone_samples():
    sample = idl_struct("pushlearn_msgs/msg/WorldState").deserialize(
        serialize_message(world_state()))
    assert (sample.frame, sample.run, sample.header.frame_id) == (12, 3, "world")
    assert (sample.header.stamp.sec, sample.header.stamp.nanosec) == (7, 250_000_000)
    assert [m.name for m in sample.models] == ["actuator", "blue"]
    assert sample.models[1].is_static and sample.models[1].pose.position.x == 0.2
    assert sample.contacts[0].distance == -1e-4
    assert (sample.applied_status, sample.applied_cmd, sample.applied_velocity.y) == \
        (WorldState.APPLIED_CAPPED, 1, -0.4)


def test_cyclone_samples_read_as_rclpy_messages():
    original = world_state()
    struct = idl_struct("pushlearn_msgs/msg/WorldState")
    assert deserialize_message(struct.deserialize(serialize_message(original)).serialize(),
                               WorldState) == original
    command = idl_struct("pushlearn_msgs/msg/ActuatorCommand")
    sample = command.deserialize(serialize_message(ActuatorCommand(cmd=1, frame=99)))
    assert deserialize_message(sample.serialize(), ActuatorCommand).frame == 99


def test_names_and_field_forms():
    assert dds_type_name("pushlearn_msgs/msg/WorldState") == \
        "pushlearn_msgs::msg::dds_::WorldState_"
    text = ("uint8 A=1  # a constant\nstring<=8 name\nint32[3] fixed\nfloat64[<=4] bounded\n"
            "Contact[] contacts\nbool flag true  # with a default\n")
    assert list(fields_of(text)) == [
        ("string", "8", None, "name"), ("int32", None, "3", "fixed"),
        ("float64", None, "<=4", "bounded"), ("Contact", None, "", "contacts"),
        ("bool", None, None, "flag")]
