"""pushlearn_msgs: every type round-trips through rclpy.serialization, constants exist,
and a WorldState crosses DDS between two processes on loopback."""

import math
import subprocess
import sys
import textwrap

import pytest
from geometry_msgs.msg import Point, Pose, Quaternion, Vector3
from rclpy.serialization import deserialize_message, serialize_message

from pushlearn_msgs.action import MoveToTarget
from pushlearn_msgs.msg import ActuatorCommand, Contact, ModelState, WorldState
from pushlearn_msgs.srv import SetPose


def _block():
    return ModelState(
        name="blue", id=1, is_static=False, shape=ModelState.SHAPE_BOX,
        scale=Vector3(x=0.5, y=0.1, z=0.1),
        pose=Pose(position=Point(x=0.0, y=0.25, z=0.05),
                  orientation=Quaternion(x=0.0, y=0.0, z=math.sin(0.1), w=math.cos(0.1))),
        lin_vel=Vector3(x=0.1, y=-0.2, z=0.0), ang_vel=Vector3(z=0.3))


def _world():
    world = WorldState(frame=42, run=3)
    world.header.frame_id = "world"
    world.header.stamp.sec = 1
    world.header.stamp.nanosec = 500_000_000
    world.models = [_block(), ModelState(name="actuator", shape=ModelState.SHAPE_SPHERE,
                                         scale=Vector3(x=0.025))]
    world.contacts = [Contact(object_a="actuator", object_b="blue",
                              position=Point(x=0.0, y=0.2, z=0.05),
                              normal=Vector3(y=-1.0), normal_force=3.5, distance=-1e-4)]
    return world


def _roundtrip(message):
    return deserialize_message(serialize_message(message), type(message))


def test_constants():
    assert ModelState.SHAPE_SPHERE == 0
    assert ModelState.SHAPE_BOX == 1
    assert (ActuatorCommand.NOTHING, ActuatorCommand.MOVE, ActuatorCommand.GRAB,
            ActuatorCommand.RELEASE) == (0, 1, 2, 3)


def test_world_state_roundtrip():
    world = _world()
    back = _roundtrip(world)
    assert back == world
    assert back.models[0].scale.x == 0.5
    assert back.contacts[0].normal_force == 3.5
    assert back.header.stamp.nanosec == 500_000_000


@pytest.mark.parametrize("message", [
    ModelState(name="x", id=7),
    Contact(object_a="a", object_b="b", normal_force=1.25),
    ActuatorCommand(cmd=ActuatorCommand.MOVE, direction=Vector3(x=0.0, y=0.5), frame=9),
    SetPose.Request(name="blue", pose=Pose(position=Point(x=1.0))),
    SetPose.Response(success=False, message="unknown object 'x'"),
    MoveToTarget.Goal(object="blue", x=0.6, y=0.7, yaw=-2.1, tolerance=0.01, max_frames=3000),
    MoveToTarget.Result(reached=True, frames=812, position_error=0.004,
                        orientation_error=0.006, message=""),
    MoveToTarget.Feedback(frame=5, position_error=0.5, orientation_error=1.0),
], ids=lambda m: type(m).__name__)
def test_every_type_roundtrips(message):
    assert _roundtrip(message) == message


SUBSCRIBER = textwrap.dedent("""
    import sys, rclpy
    from rclpy.node import Node
    from pushlearn_msgs.msg import WorldState
    rclpy.init()
    node = Node("test_listener")
    got = []
    node.create_subscription(WorldState, "world_state", got.append, 10)
    print("READY", flush=True)
    while not got:
        rclpy.spin_once(node, timeout_sec=0.1)
    w = got[0]
    print("GOT", w.frame, w.run, w.models[0].name, w.models[0].scale.x,
          w.contacts[0].normal_force, flush=True)
    node.destroy_node()
    rclpy.shutdown()
""")


def test_world_state_crosses_processes(ros_domain):
    import rclpy
    from rclpy.node import Node

    listener = subprocess.Popen([sys.executable, "-c", SUBSCRIBER], stdout=subprocess.PIPE,
                                text=True, start_new_session=True)
    try:
        assert listener.stdout.readline().strip() == "READY"
        rclpy.init()
        node = Node("test_talker")
        pub = node.create_publisher(WorldState, "world_state", 10)
        world = _world()
        try:
            for _ in range(200):
                pub.publish(world)
                rclpy.spin_once(node, timeout_sec=0.05)
                if listener.poll() is not None:
                    break
        finally:
            node.destroy_node()
            rclpy.shutdown()
        out, _ = listener.communicate(timeout=10)
        assert out.split() == ["GOT", "42", "3", "blue", "0.5", "3.5"]
    finally:
        if listener.poll() is None:
            listener.kill()
            listener.wait()
