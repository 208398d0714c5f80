"""pushlearn_cli.message_yaml: messages -> YAML exactly as ros2cli prints them (expected
texts written by hand from rosidl_runtime_py's rules), YAML -> messages, and clear errors."""

import array

import numpy
import pytest
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, Quaternion, Vector3
from pushlearn_cli.message_yaml import (
    MessageYamlError,
    message_to_dict,
    message_to_yaml,
    set_message_fields,
    yaml_to_message,
)
from sensor_msgs.msg import Imu
from std_msgs.msg import ByteMultiArray, Header, String, UInt8MultiArray

from pushlearn_msgs.action import MoveToTarget
from pushlearn_msgs.msg import ActuatorCommand, Contact, ModelState, WorldState
from pushlearn_msgs.srv import SetPose


def _world():
    world = WorldState(frame=42, run=3)
    world.header.stamp = Time(sec=1, nanosec=500_000_000)
    world.header.frame_id = "world"
    world.models = [
        ModelState(name="blue", id=1, is_static=False, shape=ModelState.SHAPE_BOX,
                   scale=Vector3(x=0.5, y=0.125, z=0.125),
                   pose=Pose(position=Point(x=0.0, y=0.25, z=0.0625),
                             orientation=Quaternion(x=0.0, y=0.0, z=0.6, w=0.8)),
                   lin_vel=Vector3(x=0.1, y=-0.2), ang_vel=Vector3(z=0.3)),
        ModelState(name="table", id=0, is_static=True, shape=ModelState.SHAPE_BOX,
                   scale=Vector3(x=2.0, y=2.0, z=0.05)),
    ]
    world.contacts = [Contact(object_a="actuator", object_b="blue",
                              position=Point(x=0.0, y=0.2, z=0.05), normal=Vector3(y=-1.0),
                              normal_force=3.5, distance=-1e-4)]
    return world


WORLD_YAML = """\
header:
  stamp:
    sec: 1
    nanosec: 500000000
  frame_id: world
frame: 42
run: 3
models:
- name: blue
  id: 1
  is_static: false
  shape: 1
  scale:
    x: 0.5
    y: 0.125
    z: 0.125
  pose:
    position:
      x: 0.0
      y: 0.25
      z: 0.0625
    orientation:
      x: 0.0
      y: 0.0
      z: 0.6
      w: 0.8
  lin_vel:
    x: 0.1
    y: -0.2
    z: 0.0
  ang_vel:
    x: 0.0
    y: 0.0
    z: 0.3
- name: table
  id: 0
  is_static: true
  shape: 1
  scale:
    x: 2.0
    y: 2.0
    z: 0.05
  pose:
    position:
      x: 0.0
      y: 0.0
      z: 0.0
    orientation:
      x: 0.0
      y: 0.0
      z: 0.0
      w: 1.0
  lin_vel:
    x: 0.0
    y: 0.0
    z: 0.0
  ang_vel:
    x: 0.0
    y: 0.0
    z: 0.0
contacts:
- object_a: actuator
  object_b: blue
  position:
    x: 0.0
    y: 0.2
    z: 0.05
  normal:
    x: 0.0
    y: -1.0
    z: 0.0
  normal_force: 3.5
  distance: -0.0001
applied_status: 0
applied_cmd: 0
applied_velocity:
  x: 0.0
  y: 0.0
  z: 0.0
"""

COMMAND_YAML = """\
header:
  stamp:
    sec: 0
    nanosec: 0
  frame_id: ''
cmd: 1
direction:
  x: 0.05
  y: -0.05
  z: 0.0
frame: 7
"""

SET_POSE_YAML = """\
name: 'blue: box'
pose:
  position:
    x: 0.25
    y: -0.5
    z: 0.05
  orientation:
    x: 0.0
    y: 0.0
    z: 0.0
    w: 1.0
"""

GOAL_YAML = """\
object: blue
x: 0.5
y: 0.25
yaw: -1.5
tolerance: 0.01
max_frames: 3000
"""


def test_world_state_prints_like_ros2cli_and_reads_back():
    world = _world()
    assert message_to_yaml(world) == WORLD_YAML
    parsed, setters = yaml_to_message(WORLD_YAML, WorldState)
    assert parsed == world
    assert setters == []


def test_actuator_command_constants_are_not_fields():
    command = ActuatorCommand(cmd=ActuatorCommand.MOVE, direction=Vector3(x=0.05, y=-0.05),
                              frame=7)
    assert message_to_yaml(command) == COMMAND_YAML
    assert "MOVE" not in message_to_dict(command)
    assert yaml_to_message(COMMAND_YAML, ActuatorCommand)[0] == command


def test_set_pose_request_quotes_strings_as_pyyaml_does():
    request = SetPose.Request(name="blue: box",
                              pose=Pose(position=Point(x=0.25, y=-0.5, z=0.05)))
    assert message_to_yaml(request) == SET_POSE_YAML
    assert yaml_to_message(SET_POSE_YAML, SetPose.Request)[0] == request


def test_move_to_target_goal_round_trip_and_partial_yaml():
    goal = MoveToTarget.Goal(object="blue", x=0.5, y=0.25, yaw=-1.5, tolerance=0.01,
                             max_frames=3000)
    assert message_to_yaml(goal) == GOAL_YAML
    assert yaml_to_message(GOAL_YAML, MoveToTarget.Goal)[0] == goal
    partial, _ = yaml_to_message("{object: red, x: 1}", MoveToTarget.Goal)
    assert (partial.object, partial.x, partial.y, partial.max_frames) == ("red", 1.0, 0.0, 0)
    assert isinstance(partial.x, float)


def test_flow_style_and_empty_input():
    assert message_to_yaml(String(data="hi"), flow_style=True) == "{data: hi}\n"
    assert yaml_to_message("", String)[0] == String()
    assert yaml_to_message("{}", String)[0] == String()


def test_no_arr_abbreviates_sequences_and_arrays():
    world = message_to_dict(_world(), no_arr=True)
    assert world["models"] == "<sequence type: pushlearn_msgs/msg/ModelState, length: 2>"
    assert message_to_dict(Imu(), no_arr=True)["orientation_covariance"] == \
        "<array type: double[9]>"


def test_no_str_and_truncation():
    assert message_to_dict(String(data="abcdef"), no_str=True) == \
        {"data": "<string length: <6>>"}
    assert message_to_dict(String(data="abcdef"), truncate_length=3) == {"data": "abc..."}
    array_message = UInt8MultiArray(data=[1, 2, 3, 4])
    assert message_to_dict(array_message, truncate_length=2)["data"] == [1, 2, "..."]
    assert message_to_dict(array_message)["data"] == [1, 2, 3, 4]


def test_fixed_arrays_become_lists_of_python_floats():
    imu = Imu()
    imu.orientation_covariance[0] = 0.5
    covariance = message_to_dict(imu)["orientation_covariance"]
    assert covariance == [0.5] + [0.0] * 8
    assert all(type(v) is float for v in covariance)
    parsed, _ = yaml_to_message("{angular_velocity_covariance: [1, 2, 3, 4, 5, 6, 7, 8, 9]}",
                                Imu)
    assert isinstance(parsed.angular_velocity_covariance, numpy.ndarray)
    assert parsed.angular_velocity_covariance.tolist() == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0,
                                                           8.0, 9.0]


def test_byte_and_uint8_sequences():
    message = ByteMultiArray(data=[b"a", b"\x01"])
    assert message_to_dict(message)["data"] == ["a", "\x01"]
    assert 'data:\n- a\n- "\\x01"\n' in message_to_yaml(message)
    assert yaml_to_message("{data: [97, 1]}", ByteMultiArray)[0].data == [b"a", b"\x01"]
    uint8, _ = yaml_to_message("{data: [1, 2, 255]}", UInt8MultiArray)
    assert uint8.data == array.array("B", [1, 2, 255])


def test_header_auto_and_time_now_return_setters():
    command, setters = yaml_to_message("{header: auto, cmd: 2}", ActuatorCommand,
                                       expand_stamps=True)
    assert command.cmd == 2 and len(setters) == 1
    setters[0](Time(sec=5, nanosec=6))
    assert command.header.stamp == Time(sec=5, nanosec=6)
    header, setters = yaml_to_message("{stamp: now, frame_id: world}", Header,
                                      expand_stamps=True)
    setters[0](Time(sec=9))
    assert (header.stamp.sec, header.frame_id) == (9, "world")
    with pytest.raises(MessageYamlError, match="header"):
        yaml_to_message("{header: auto}", ActuatorCommand)


@pytest.mark.parametrize("text, message_class, fragment", [
    ("{dat: hi}", String, "has no field 'dat'"),
    ("{frame: abc}", WorldState, "field 'frame' expects an integer"),
    ("{frame: 1.5}", WorldState, "field 'frame' expects an integer"),
    ("{cmd: 300}", ActuatorCommand, "field 'cmd' expects a uint8 in [0, 255], got 300"),
    ("{frame: -1}", WorldState, "field 'frame' expects a uint64 in [0, 18446744073709551615]"),
    ("{direction: 3}", ActuatorCommand, "field 'direction' of type geometry_msgs/msg/Vector3"),
    ("{direction: {x: [1]}}", ActuatorCommand, "field 'direction.x' expects a number"),
    ("{models: {name: a}}", WorldState, "field 'models' expects a list"),
    ("{models: [{name: a}, {nme: b}]}", WorldState, "at 'models[1].nme'"),
    ("{is_static: 'false'}", ModelState, "field 'is_static' expects true or false"),
    ("{data: [300]}", ByteMultiArray, "field 'data[0]' expects a byte"),
    ("{data: [1, 256]}", UInt8MultiArray, "field 'data[1]' expects a uint8 in [0, 255]"),
    ("{orientation_covariance: [1, 2]}", Imu, "expects exactly 9 values, got 2"),
    ("{header: {frame_id: [a]}}", Imu, "field 'header.frame_id' expects a string"),
    ("[1, 2]", String, "must be a YAML dictionary"),
    ("{data: 'unterminated", String, "invalid YAML"),
])
def test_bad_values_name_the_field(text, message_class, fragment):
    with pytest.raises(MessageYamlError) as error:
        yaml_to_message(text, message_class)
    assert fragment in str(error.value)
    assert "\n" not in str(error.value)


def test_set_message_fields_fills_in_place():
    command = ActuatorCommand()
    assert set_message_fields(command, {"direction": {"y": 2}}) == []
    assert command.direction == Vector3(y=2.0)
