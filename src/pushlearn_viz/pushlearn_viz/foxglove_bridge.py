"""foxglove_bridge: the graph's topics, live, for Foxglove (app or browser) over the Foxglove
WebSocket protocol (foxglove-sdk), on ``ws://127.0.0.1:8765`` by default.

Each relayed topic is a channel with message encoding ``cdr`` and its ``ros2msg`` schema
(the complete definition from the installed interface files, as the bags hold it:
pushlearn_bag.definitions); messages are taken raw (serialized) from DDS and passed on
byte for byte, only while a client is subscribed to the channel.

The fixed frame: the bridge's own channel ``/world_frame``
(``geometry_msgs/msg/TransformStamped``, parent ``world``, child ``ground``, identity) makes
``world`` the root of the viewer's frame tree, so a 3D panel shows the markers (all in
``world``) without a frame set by hand. ``tf2_msgs`` is not available as a PyPI wheel, so no
ROS ``/tf_static`` is published; the transform is sent again to every new subscriber and
once per ``frame_period`` s.

Parameters (defaults): host (127.0.0.1), port (8765; 0 = any free port, logged), topics
(world_state, scene_markers, prediction, prediction_markers, model_status; an entry is a
topic of the graph or ``name:pkg/msg/Type``, quoted on the command line for YAML:
``-p "topics:=['world_state', '/clock:rosgraph_msgs/msg/Clock']"``), frame_period (1.0 s).
"""

from __future__ import annotations

import importlib
import ipaddress
import sys
import time

import foxglove
from foxglove import Channel, Schema
from foxglove.websocket import ServerListener
from geometry_msgs.msg import TransformStamped
from pushlearn_bag.definitions import full_definition
from pushlearn_common.cdr import WORLD_FRAME
from pushlearn_common.executor_loop import run_node
from pushlearn_common.plausibility import Range, check_integer, check_number
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message

from .topics import GRAPH_TOPICS, relayed_topics

WORLD_FRAME_TOPIC = "/world_frame"
WORLD_FRAME_CHILD = "ground"  # the table plane of the scenarios, z = 0 in world
TRANSFORM_TYPE = "geometry_msgs/msg/TransformStamped"
QOS = {
    "stream": QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                         reliability=ReliabilityPolicy.RELIABLE),
    "latched": QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL),
    "volatile": QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                           reliability=ReliabilityPolicy.RELIABLE),
}
PARAMETER_RANGES = {"port": Range(0, 65535), "frame_period": Range(0.01, 3600.0, "s")}


def message_class(type_name: str):
    """The Python class of 'pkg/msg/Type'; ValueError when it is not installed."""
    package, _, name = type_name.split("/")
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError):
        raise ValueError(f"message type {type_name} is not installed") from None


def is_loopback(host: str) -> bool:
    """Whether ``host`` (an address or 'localhost') is on loopback; a host name is not."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def ros2msg_channel(topic: str, type_name: str) -> Channel:
    return Channel(topic, message_encoding="cdr",
                   schema=Schema(name=type_name, encoding="ros2msg",
                                 data=full_definition(type_name).encode()))


def world_frame_message() -> bytes:
    """Serialized TransformStamped world -> ground, identity (stamp 0: valid at any time)."""
    transform = TransformStamped(child_frame_id=WORLD_FRAME_CHILD)
    transform.header.frame_id = WORLD_FRAME
    transform.transform.rotation.w = 1.0
    return serialize_message(transform)


class WorldFrameResender(ServerListener):
    """Sends the world frame to a client as soon as it subscribes to its channel."""

    def __init__(self, channel: Channel, message: bytes):
        self.channel, self.message = channel, message

    def on_subscribe(self, client, channel):
        if channel.id == self.channel.id():
            self.channel.log(self.message, log_time=time.time_ns())


class FoxgloveBridge(Node):
    """Relays raw CDR messages from ROS topics to Foxglove WebSocket channels."""

    def __init__(self):
        super().__init__("foxglove_bridge")
        host = self.declare_parameter("host", "127.0.0.1").value
        port = self.declare_parameter("port", 8765).value
        entries = self.declare_parameter("topics", list(GRAPH_TOPICS)).value
        frame_period = self.declare_parameter("frame_period", 1.0).value
        check_integer(port, "parameter port", PARAMETER_RANGES["port"])
        check_number(frame_period, "parameter frame_period", PARAMETER_RANGES["frame_period"])
        if not is_loopback(host):
            self.get_logger().warning(f"serving on {host}: reachable from other hosts")
        topics = relayed_topics(entries)
        self.channels = {}
        for topic in topics:
            msg_type = message_class(topic.type_name)
            resolved = self.resolve_topic_name(topic.name)
            channel = ros2msg_channel(resolved, topic.type_name)
            self.channels[resolved] = channel
            self.create_subscription(msg_type, resolved, self.relay_to(channel),
                                     QOS[topic.qos], raw=True)
        self.frame_channel = ros2msg_channel(WORLD_FRAME_TOPIC, TRANSFORM_TYPE)
        self.frame_message = world_frame_message()
        try:
            self.server = foxglove.start_server(
                name="pushlearn", host=host, port=port,
                server_listener=WorldFrameResender(self.frame_channel, self.frame_message))
        except Exception as err:  # the SDK raises its own error types; one line either way
            raise RuntimeError(f"cannot serve on {host}:{port}: {err}") from None
        self.create_timer(frame_period, self.send_world_frame)
        self.get_logger().info(
            f"serving {', '.join(self.channels)} and {WORLD_FRAME_TOPIC} on "
            f"ws://{host}:{self.server.port}")

    def relay_to(self, channel: Channel):
        def relay(data: bytes):
            if channel.has_sinks():
                channel.log(data, log_time=time.time_ns())
        return relay

    def send_world_frame(self):
        if self.frame_channel.has_sinks():
            self.frame_channel.log(self.frame_message, log_time=time.time_ns())

    def close(self):
        self.server.stop()


def main(args=None):
    return run_node(FoxgloveBridge, (ValueError, RuntimeError, ParameterException),
                    "foxglove_bridge", args,
                    stopping=lambda node: node.close())


if __name__ == "__main__":
    sys.exit(main())
