"""Bad world states never teach a model anything (issue 6, "Bad input").

World states with NaN/inf, no objects, duplicate ids, unknown shapes, absurd coordinates, or
a repeated or older frame number are rejected by the model node with a throttled warning
and a counter; the model learns nothing from them and keeps serving the frames after them.
Many generated examples go through the model node's own ``on_world`` in this process (the
node's code, no DDS in between); a few go over DDS to a model_node process."""

import copy
import math
import time

import pytest
import rclpy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from model_state import assert_same_state
from pushlearn_models.conversions import action_to_msg, world_to_msg
from pushlearn_models.core.state import Action
from pushlearn_models.evaluation.inprocess import make_world, world_state
from pushlearn_models.model_node import ModelNode
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message

from pushlearn_msgs.msg import ActuatorCommand, WorldState

pytest_plugins = ("node_fixtures",)

PUSH = Action(0.0, 0.5)
STREAM_FRAMES = 120
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                 reliability=ReliabilityPolicy.RELIABLE)

NUMERIC_FIELDS = [
    ("pose", "position", "x"), ("pose", "position", "y"), ("pose", "orientation", "z"),
    ("pose", "orientation", "w"), ("lin_vel", "x"), ("lin_vel", "y"), ("ang_vel", "z"),
    ("scale", "x"), ("scale", "y"),
]


@pytest.fixture(scope="module")
def valid_stream():
    """World-state messages of one push run of the physics core (frames 0..STREAM_FRAMES)."""
    world = make_world("thesis")
    try:
        states = [world_state(world)]
        for _ in range(STREAM_FRAMES):
            world.step(*PUSH.vector)
            states.append(world_state(world))
    finally:
        world.close()
    return [world_to_msg(s) for s in states]


def set_field(model, path, value):
    target = model
    for name in path[:-1]:
        target = getattr(target, name)
    setattr(target, path[-1], value)


corruptions = st.one_of(
    st.tuples(st.just("non-finite"), st.integers(0, 1), st.sampled_from(NUMERIC_FIELDS),
              st.sampled_from([math.nan, math.inf, -math.inf])),
    # beyond the workspace of pushlearn_common.plausibility (|x|, |y| <= 10 m)
    st.tuples(st.just("absurd"), st.integers(0, 1), st.sampled_from(NUMERIC_FIELDS[:2]),
              st.sampled_from([10.5, -10.001, 1e6, 1e9, -1e9, 1e12])),
    st.tuples(st.just("empty")),
    st.tuples(st.just("duplicate id")),
    st.tuples(st.just("unknown shape"), st.integers(2, 255)),
    st.tuples(st.just("repeated")),
    st.tuples(st.just("older"), st.integers(1, 5)),
)


def corrupt(msg, last, corruption):
    """A bad copy of ``msg`` (the frame after ``last``, the newest accepted one)."""
    kind = corruption[0]
    if kind == "repeated":
        return copy.deepcopy(last)
    bad = copy.deepcopy(msg)
    if kind in ("non-finite", "absurd"):
        _, index, path, value = corruption
        set_field(bad.models[index], path, value)
    elif kind == "empty":
        bad.models = []
    elif kind == "duplicate id":
        bad.models[1].id = bad.models[0].id
    elif kind == "unknown shape":
        bad.models[1].shape = corruption[1]
    elif kind == "older":
        # frame 0 of the same run would be a restart (a new episode), not an old frame
        bad.frame, bad.run = max(last.frame - corruption[1], 1), last.run
    return bad


class InProcessModel:
    """The model node's code fed directly: frame k, then another controller's command k."""

    def __init__(self, stream):
        self.stream = stream
        self.node = ModelNode()
        self.index = 0
        self.last = None

    def message(self, index):
        msg = copy.deepcopy(self.stream[index % len(self.stream)])
        msg.run = index // len(self.stream)  # after the last frame: a new run
        return msg

    def feed_valid(self):
        msg = self.message(self.index)
        self.node.on_world(msg)
        self.node.on_command(serialize_message(action_to_msg(PUSH, msg.frame)))
        self.index += 1
        self.last = msg
        return msg


@pytest.fixture
def in_process_model(ros_domain, valid_stream):
    rclpy.init()
    model = InProcessModel(valid_stream)
    try:
        yield model
    finally:
        model.node.destroy_node()
        rclpy.try_shutdown()


def test_bad_frames_are_rejected_and_teach_nothing(in_process_model):
    model = in_process_model
    for _ in range(5):
        model.feed_valid()
    node = model.node
    assert node.counts["learned"] == 4

    @settings(max_examples=150, deadline=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(corruption=corruptions)
    def bad_frame_changes_nothing(corruption):
        while corruption[0] == "older" and model.last.frame < 2:
            model.feed_valid()  # an older frame needs a frame before the newest one
        before = dict(node.counts)
        state = node.model.state_dict()
        world = node.world
        node.on_world(corrupt(model.message(model.index), model.last, corruption))
        assert node.counts["rejected"] == before["rejected"] + 1, corruption
        assert node.counts["learned"] == before["learned"]
        assert node.world is world  # the last accepted frame is still the reference
        assert_same_state(node.model.state_dict(), state)
        model.feed_valid()  # keeps serving: the next good frame is learned
        assert node.counts["learned"] == before["learned"] + (model.last.frame > 0)

    bad_frame_changes_nothing()


class StreamClient:
    """Publishes world states and commands to a model_node process; waits for its answers."""

    def __init__(self, client):
        self.client = client
        self.world_pub = client.node.create_publisher(WorldState, "world_state", QOS)
        self.command_pub = client.node.create_publisher(ActuatorCommand, "actuator_command", QOS)

    def wait_matched(self):
        self.client.wait(lambda: self.world_pub.get_subscription_count() > 0
                         and self.command_pub.get_subscription_count() > 0, 30, "model node")

    def feed_valid(self, msg):
        """Frame ``msg`` and the command for it, until the model predicts the next frame.
        The frame is sent again every 0.5 s (the first ones may go out before the model's
        reader has matched; a copy that does arrive twice counts as one rejection)."""
        predictions = self.client.predictions
        command = action_to_msg(PUSH, msg.frame)
        deadline = time.monotonic() + 10.0
        sent_at = -math.inf
        while not any(p.frame == msg.frame + 1 and p.run == msg.run for p in predictions):
            assert time.monotonic() < deadline, f"no prediction after frame {msg.frame}"
            if time.monotonic() - sent_at > 0.5:
                self.world_pub.publish(msg)
                sent_at = time.monotonic()
            self.command_pub.publish(command)
            time.sleep(0.02)


def status_after(client, condition, what):
    client.wait(lambda: client.status and condition(client.status[-1]), 15, what)
    return client.status[-1]


def test_bad_frames_over_dds_are_counted_warned_about_once_and_teach_nothing(
        client, start_model, valid_stream):
    model = start_model("model:=gating")
    stream = StreamClient(client)
    stream.wait_matched()
    for msg in valid_stream[:6]:
        stream.feed_valid(msg)
    learned = status_after(client, lambda s: s["learned"] == 5, "5 learned frames")
    examples = []

    @settings(max_examples=8, deadline=None, database=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(corruption=corruptions)
    def collect(corruption):
        examples.append(corruption)

    collect()
    last = valid_stream[5]
    log_before = len(model.output())
    for corruption in examples:
        for _ in range(5):  # each bad frame five times: 5 x 8 rejections in well under 2 s
            stream.world_pub.publish(corrupt(valid_stream[6], last, corruption))
    rejected = learned["rejected"] + 5 * len(examples)
    status = status_after(client, lambda s: s["rejected"] == rejected, f"{rejected} rejections")
    assert status["learned"] == learned["learned"]
    assert status["node_counts"] == learned["node_counts"]
    warnings = model.output()[log_before:].count("rejected a world state")
    assert 1 <= warnings <= 2, model.output()  # throttled: one every 2 s at most
    for msg in valid_stream[6:9]:  # keeps serving
        stream.feed_valid(msg)
    status = status_after(client, lambda s: s["learned"] == 8, "8 learned frames")
    assert status["rejected"] == rejected and model.proc.poll() is None
