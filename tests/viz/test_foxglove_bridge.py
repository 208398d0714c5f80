"""The live view: foxglove_bridge (its own process) beside a realtime simulator, and a
Foxglove WebSocket client (foxglove_client.py) as a browser's Foxglove would connect: the
graph's topics are advertised with their ros2msg schemas, >= 100 world states arrive within
5 s of subscribing and decode with a decoder built from the advertised schema text alone
(mcap_ros2, as Foxglove decodes them) and with rclpy, byte-identical to what a ROS subscriber
receives; the world frame arrives too."""

import asyncio
import re
import threading

import pytest
import rclpy
from conftest import installed_executable
from foxglove_client import FoxgloveClient
from mcap_ros2._dynamic import generate_dynamic
from pushlearn_bag.definitions import full_definition
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from pushlearn_msgs.msg import WorldState

START_TIMEOUT = 60.0  # s: node start-up on a loaded 2-core machine
WINDOW = 5.0  # s after subscribing: the bound for >= 100 world states
EXPECTED_CHANNELS = {
    "/world_state": "pushlearn_msgs/msg/WorldState",
    "/prediction": "pushlearn_msgs/msg/WorldState",
    "/scene_markers": "visualization_msgs/msg/MarkerArray",
    "/prediction_markers": "visualization_msgs/msg/MarkerArray",
    "/model_status": "std_msgs/msg/String",
    "/world_frame": "geometry_msgs/msg/TransformStamped",
}


@pytest.fixture
def bridge_url(start_process):
    sim = start_process([installed_executable("pushlearn_sim", "sim_node"), "--ros-args",
                         "-p", "mode:=realtime"], name="sim")
    assert sim.wait_for_output("scenario", START_TIMEOUT), sim.output()
    bridge = start_process([installed_executable("pushlearn_viz", "foxglove_bridge"),
                            "--ros-args", "-p", "port:=0"], name="bridge")
    assert bridge.wait_for_output("serving", START_TIMEOUT), bridge.output()
    match = re.search(r"on ws://(127\.0\.0\.1):(\d+)", bridge.output())
    assert match, bridge.output()
    return f"ws://{match[1]}:{match[2]}"


class RawWorldStates:
    """The serialized world states as a ROS subscriber of the test process receives them."""

    def __init__(self, domain):
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("raw_world_states", context=self.context)
        self.received = []
        self.first = threading.Event()  # set with the first world state received
        self.node.create_subscription(WorldState, "world_state", self._append,
                                      QoSProfile(depth=1000,
                                                 reliability=ReliabilityPolicy.RELIABLE),
                                      raw=True)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def _append(self, data):
        self.received.append(data)
        self.first.set()

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


async def session(url):
    async with FoxgloveClient(url) as client:
        await client.wait_for_channels(EXPECTED_CHANNELS, START_TIMEOUT)
        await client.subscribe(["/world_state", "/scene_markers", "/world_frame"])
        await client.collect(lambda c: len(c.messages.get("/world_state", ())) >= 100
                             and "/scene_markers" in c.messages
                             and "/world_frame" in c.messages, WINDOW)
        return client


def test_a_websocket_client_gets_the_graph_with_schemas_and_decodes_world_states(bridge_url,
                                                                                 ros_domain):
    direct = RawWorldStates(ros_domain)
    try:
        # Matched first: its DDS match with the simulator is apart from the bridge's, and a
        # session begun before it saw no frame in common (0 of 100+, once in 3 runs).
        assert direct.first.wait(START_TIMEOUT), "no world state at the ROS subscriber"
        client = asyncio.run(session(bridge_url))
    finally:
        direct.close()
    assert client.server_info["name"] == "pushlearn"
    for topic, schema_name in EXPECTED_CHANNELS.items():
        channel = client.channels[topic]
        assert (channel["encoding"], channel["schemaName"], channel["schemaEncoding"]) == \
            ("cdr", schema_name, "ros2msg"), channel
        assert channel["schema"] == full_definition(schema_name)
    assert "MSG: pushlearn_msgs/ModelState" in client.channels["/world_state"]["schema"]

    states = client.messages["/world_state"]
    assert len(states) >= 100, f"{len(states)} world states within {WINDOW} s"
    decode = generate_dynamic("pushlearn_msgs/msg/WorldState",
                              client.channels["/world_state"]["schema"])
    frames = []
    for _, payload in states:
        from_schema = decode["pushlearn_msgs/msg/WorldState"](payload)
        from_rclpy = deserialize_message(payload, WorldState)
        assert from_schema.frame == from_rclpy.frame and from_schema.run == from_rclpy.run
        assert from_schema.header.frame_id == "world"
        assert [m.name for m in from_schema.models] == ["actuator", "blue"]
        assert from_schema.models[1].pose.position.y == pytest.approx(
            from_rclpy.models[1].pose.position.y, abs=0.0)
        frames.append((from_schema.run, from_schema.frame))
    assert frames == sorted(frames) and len(set(frames)) == len(frames)
    # relayed byte for byte: the same frames as a ROS subscriber got them
    by_frame = {}
    for data in direct.received:
        msg = deserialize_message(data, WorldState)
        by_frame[(msg.run, msg.frame)] = data
    common = [(key, payload) for key, (_, payload) in zip(frames, states, strict=True)
              if key in by_frame]
    assert len(common) >= 50, f"{len(common)} frames seen by both"
    assert all(by_frame[key] == payload for key, payload in common)

    markers = generate_dynamic("visualization_msgs/msg/MarkerArray",
                               client.channels["/scene_markers"]["schema"])
    scene = markers["visualization_msgs/msg/MarkerArray"](client.messages["/scene_markers"][0][1])
    assert {m.header.frame_id for m in scene.markers} == {"world"}

    transform = generate_dynamic("geometry_msgs/msg/TransformStamped",
                                 client.channels["/world_frame"]["schema"])
    frame = transform["geometry_msgs/msg/TransformStamped"](client.messages["/world_frame"][0][1])
    assert (frame.header.frame_id, frame.child_frame_id) == ("world", "ground")
    rotation = frame.transform.rotation
    assert (rotation.x, rotation.y, rotation.z, rotation.w) == (0.0, 0.0, 0.0, 1.0)
