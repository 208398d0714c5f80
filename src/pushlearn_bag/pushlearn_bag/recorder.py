"""recorder: records ROS 2 topics into a rosbag2 MCAP bag (like `ros2 bag record`).

    recorder [-a|--all] [TOPIC ...] [-e|--regex REGEX] [-x|--exclude-regex REGEX]
             [-o|--output DIR] [-s|--storage mcap] [--compression zstd|lz4|none]
             [--include-hidden-topics] [--ros-args ...]

Subscriptions are raw (serialised bytes go straight into the bag) with QoS adapted to the
publishers found on the graph; the graph is polled so that topics appearing later are picked
up. Parameters: discovery_period_s (0.2), queue_depth (1000), flush_period_s (1.0),
chunk_size (786432), frame_topic (/world_state), progress (false), sequence_topics
([/prediction, /actuator_command]). SIGINT/SIGTERM close the
bag cleanly; an unusable output directory or a full disk ends the recorder with a one-line
error and exit status 1.

Frame accounting: every message of ``frame_topic`` (pushlearn_msgs/WorldState) is checked
for gaps in its (run, frame) counter and the middleware's sample-lost events are counted
(pushlearn_bag.progress); the last log line and the bag's metadata (custom_data, shown by
`ros2 bag info`) say how many frames are missing. Recorder in the loop: with
``progress:=true`` it publishes ``recorder_progress`` (pushlearn_msgs/RecorderProgress) after
every frame-topic message it has written, which a lock-step sim_node with
``wait_for_recorder:=true`` waits for before it steps past that frame. Its own progress topic
is never recorded.

Message accounting: the topics of ``sequence_topics`` are taken with their message info
(every POLL_PERIOD s, and at the stop) and checked for gaps in the publisher's sequence numbers
(pushlearn_bag.sequence_gaps): the last log line and the bag's metadata say how many messages
of each are missing. The EventsExecutor cannot pass the message info to a callback (rclpy
7.1.6 raises SystemError), so these subscriptions are not seen by it.
"""

import argparse
import functools
import os
import re
import sys
import time

import rclpy
import rclpy.logging
from pushlearn_common.executor_loop import PUBLICATION_MODE, SPIN_TIMEOUT, stop_on_signals
from pushlearn_common.frame_peek import peek_run_frame
from pushlearn_common.recorder_progress import PROGRESS_QOS, PROGRESS_TOPIC
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden
from rclpy.type_support import check_is_valid_msg_type

from pushlearn_bag.cli_args import split_ros_args
from pushlearn_bag.metadata import FRAME_ACCOUNTING_KEYS
from pushlearn_bag.progress import FrameProgress
from pushlearn_bag.qos import profiles_to_yaml, subscription_profile
from pushlearn_bag.reader import message_class
from pushlearn_bag.sequence_gaps import SequenceGaps
from pushlearn_bag.writer import COMPRESSIONS, DEFAULT_CHUNK_SIZE, BagWriter
from pushlearn_msgs.msg import RecorderProgress

STORAGE_IDS = ("mcap",)
POLL_PERIOD = 0.05  # s between two takes from the sequence-counted subscriptions


def default_bag_name(now=None):
    """rosbag2's default output directory name, rosbag2_YYYY_MM_DD-HH_MM_SS (local time)."""
    return time.strftime("rosbag2_%Y_%m_%d-%H_%M_%S", time.localtime(now))


def parse_args(argv):
    parser = argparse.ArgumentParser(
        prog="recorder", description="Record ROS 2 topics into a rosbag2 MCAP bag.")
    parser.add_argument("topics", nargs="*", metavar="TOPIC", help="topics to record")
    parser.add_argument("-a", "--all", action="store_true", help="record all topics")
    parser.add_argument("-e", "--regex", default="", help="record topics matching REGEX")
    parser.add_argument("-x", "--exclude-regex", default="",
                        help="do not record topics matching REGEX")
    parser.add_argument("-o", "--output", default="", help="bag directory to create "
                        "(default: rosbag2_YYYY_MM_DD-HH_MM_SS)")
    parser.add_argument("-s", "--storage", default="mcap", choices=STORAGE_IDS,
                        help="storage format (mcap)")
    parser.add_argument("--compression", default="zstd", choices=sorted(COMPRESSIONS),
                        help="chunk compression (default zstd)")
    parser.add_argument("--include-hidden-topics", action="store_true",
                        help="also record hidden topics (e.g. action feedback) with -a/-e")
    args = parser.parse_args(argv)
    if not (args.all or args.topics or args.regex):
        parser.error("need to specify one of --all, --regex or topics")
    for pattern in (args.regex, args.exclude_regex):
        try:
            re.compile(pattern)
        except re.error as exc:
            parser.error(f"invalid regular expression {pattern!r}: {exc}")
    args.topics = [t if t.startswith("/") else "/" + t for t in args.topics]
    return args


class TopicSelection:
    """Which graph topics to record: explicit names always; with --all or --regex every
    (non-hidden unless asked) topic that matches and is not excluded."""

    def __init__(self, topics=(), record_all=False, regex="", exclude_regex="",
                 include_hidden=False):
        self.topics = set(topics)
        self.record_all = record_all
        self.regex = re.compile(regex) if regex else None
        self.exclude = re.compile(exclude_regex) if exclude_regex else None
        self.include_hidden = include_hidden

    def wants(self, topic):
        if topic in self.topics:
            return True
        if self.exclude and self.exclude.search(topic):
            return False
        if topic_or_service_is_hidden(topic) and not self.include_hidden:
            return False
        return self.record_all or bool(self.regex and self.regex.search(topic))


class Recorder(Node):
    """Discovers topics and writes every message received on them into a BagWriter."""

    def __init__(self, selection, writer_factory, stop: Future | None = None):
        super().__init__("rosbag2_recorder")
        self.stop = Future() if stop is None else stop
        self.write_error = None  # the OSError that ended the recording (e.g. a full disk)
        number = ParameterDescriptor(dynamic_typing=True)  # `:=1` and `:=1.0` both work
        self.declare_parameter("discovery_period_s", 0.2, number)
        self.declare_parameter("queue_depth", 1000)
        self.declare_parameter("flush_period_s", 1.0, number)
        self.declare_parameter("chunk_size", DEFAULT_CHUNK_SIZE)
        self._frame_topic = self.declare_parameter("frame_topic", "/world_state").value
        publish_progress = self.declare_parameter("progress", False).value
        self._sequence_topics = set(self.declare_parameter(
            "sequence_topics", ["/prediction", "/actuator_command"]).value)
        self._selection = selection
        self._depth = int(self.get_parameter("queue_depth").value)
        period = float(self.get_parameter("discovery_period_s").value)
        if self._depth <= 0 or period <= 0:
            raise ValueError("parameters queue_depth and discovery_period_s must be positive")
        self.writer = writer_factory(
            flush_period_s=float(self.get_parameter("flush_period_s").value),
            chunk_size=int(self.get_parameter("chunk_size").value))
        self._subscriptions_by_topic = {}
        self._sequenced = {}  # topic -> (rcl subscription, message type, SequenceGaps)
        self._skipped = set()
        self.frames = FrameProgress()
        self._progress = self.create_publisher(RecorderProgress, PROGRESS_TOPIC,
                                               PROGRESS_QOS) if publish_progress else None
        if self._progress is not None:
            self._skipped.add(self._progress.topic_name)  # never record its own progress
        self.get_logger().info(f"Recording to '{self.writer.bag_dir}'...")
        self._discover()
        self.create_timer(period, self._discover)
        self.create_timer(min(period, 0.25), lambda: self._guarded(self.writer.flush_if_due))
        self.create_timer(POLL_PERIOD, self._take_sequenced)

    def _discover(self):
        for topic, types in self.get_topic_names_and_types():
            if topic in self._subscriptions_by_topic or topic in self._sequenced \
                    or topic in self._skipped:
                continue
            if not self._selection.wants(topic):
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue  # nothing to record until someone publishes
            self._subscribe(topic, types[0], publishers)

    def _subscribe(self, topic, type_name, publishers):
        try:
            cls = message_class(type_name)
        except (ImportError, AttributeError, ValueError) as exc:
            self.get_logger().warning(f"Not recording '{topic}': type {type_name} is not "
                                      f"available ({exc})")
            self._skipped.add(topic)
            return
        offered = [p.qos_profile for p in publishers]
        digest = str(publishers[0].topic_type_hash)
        self.writer.add_topic(topic, type_name, profiles_to_yaml(offered),
                              digest if digest.startswith("RIHS") else None)
        is_frame_topic = topic == self._frame_topic
        qos = subscription_profile(offered, self._depth)
        if topic in self._sequence_topics and not is_frame_topic:
            check_is_valid_msg_type(cls)  # imports its type support
            with self.handle:
                handle = _rclpy.Subscription(self.handle, cls, topic, qos.get_c_qos_profile())
            self._sequenced[topic] = (handle, cls, SequenceGaps(topic))
            self.get_logger().info(f"Subscribed to topic '{topic}' (sequence numbers counted)")
            return
        callback = self._record_frame if is_frame_topic else functools.partial(self._record,
                                                                               topic)
        events = SubscriptionEventCallbacks(
            message_lost=lambda info: self.frames.add_lost(info.total_count_change)) \
            if is_frame_topic else None
        self._subscriptions_by_topic[topic] = self.create_subscription(
            cls, topic, callback, qos, raw=True,
            event_callbacks=events)
        self.get_logger().info(f"Subscribed to topic '{topic}'")

    def _record(self, topic, data):
        """Write one message; its log time is the time it was taken (wall clock). The
        EventsExecutor cannot pass the middleware's MessageInfo to a raw callback, so the
        sender's send time is unknown here and the publish time is the receive time too."""
        self._guarded(self.writer.write, topic, data, time.time_ns())

    def _guarded(self, write, *args):
        """Call a writer method; an OSError (full disk, file too large) ends the recording
        instead of escaping from the callback (the executor would log it as a fatal callback
        exception with its stack): spin() raises it once the executor has stopped. Returns
        whether it was written."""
        if self.write_error is not None:
            return False
        try:
            write(*args)
        except OSError as exc:
            self.write_error = exc
            if not self.stop.done():
                self.stop.set_result(None)
            return False
        return True

    def _record_frame(self, data, log_time_ns=None, publish_time_ns=None):
        """Write one frame-topic message, count it and report the progress."""
        log_time_ns = time.time_ns() if log_time_ns is None else log_time_ns
        if not self._guarded(self.writer.write, self._frame_topic, data, log_time_ns,
                             publish_time_ns):
            return
        key = peek_run_frame(data)
        if key is None or not self.frames.add(*key):
            return
        if self._progress is not None:
            self._progress.publish(RecorderProgress(
                run=key[0], frame=key[1], messages=self.writer.message_count,
                missing=self.frames.missing))

    def _take_sequenced(self):
        """Write every message waiting on the sequence-counted subscriptions and count the
        gaps in their publishers' sequence numbers. The publishers are counted before each
        take (not at discovery's slower pace), so that the samples of a second publisher are
        not counted as the first one's. Returns how many were written."""
        taken_count = 0
        for topic, (handle, msg_type, sequence) in self._sequenced.items():
            sequence.publishers_matched(self.count_publishers(topic))
            for data, received, sent, sequence_number in _waiting(handle, msg_type):
                if not self._guarded(self.writer.write, topic, data, received, sent):
                    return taken_count
                sequence.add(sequence_number)
                taken_count += 1
        return taken_count

    def close_sequenced(self):
        """Destroy the sequence-counted subscriptions (before the node); their accounting
        stays."""
        for handle, _, _ in self._sequenced.values():
            handle.destroy_when_not_in_use()

    @property
    def sequences(self):
        return [sequence for _, _, sequence in self._sequenced.values()]

    def drain(self):
        """Take and write every message still waiting on any subscription (when the recording
        stops, a recorder that lags behind the graph still holds some); their log time is
        the middleware's receive time, their publish time the sender's source timestamp
        (both wall clock, as rosbag2 writes them). Returns how many were written."""
        drained = 0
        for topic, subscription in self._subscriptions_by_topic.items():
            for data, received, sent, _ in _waiting(subscription.handle, subscription.msg_type):
                if topic == self._frame_topic:
                    self._record_frame(data, received, sent)
                else:
                    self._guarded(self.writer.write, topic, data, received, sent)
                drained += 1
        return drained + self._take_sequenced()


def _waiting(handle, msg_type):
    """Take the messages waiting on an rcl subscription, one at a time, as (serialized data,
    receive time, send time, publication sequence number): the times are the middleware's
    (wall clock, ns; the receive time is now where it reports none, the send time the
    receive time)."""
    with handle:
        while (taken := handle.take_message(msg_type, True)) is not None:
            data, info = taken
            received = info["received_timestamp"] or time.time_ns()
            yield data, received, info["source_timestamp"] or received, \
                info["publication_sequence_number"]


def spin(node, stop: Future | None = None):
    """Spin a C++ EventsExecutor until ``stop`` is done or the context goes down: it takes each
    message and calls the raw callback for a fraction of the cost of a Python executor's
    wait-set round (which took ~70% of this process's CPU in the whole-graph profile). Its
    spin() without a timeout never runs timers in rclpy 7.1.6, so it is spun in slices. A
    context shut down by someone else between two rcl calls of a callback (e.g. while
    discovery subscribes to a new topic) ends the recording like a signal; other rcl errors
    propagate. Messages still waiting when it ends are written before it returns; a write
    error that ended the recording (``node.write_error``) is raised instead."""
    executor = EventsExecutor()
    executor.add_node(node)
    stop = Future() if stop is None else stop
    try:
        while rclpy.ok() and not stop.done():
            try:
                executor.spin_until_future_complete(stop, timeout_sec=SPIN_TIMEOUT)
            except _rclpy.RCLError:
                if rclpy.ok():
                    raise
            except ExternalShutdownException:
                return
    finally:
        executor.remove_node(node)
    if node.write_error is not None:
        raise node.write_error
    waiting = node.drain()
    if waiting:
        node.get_logger().info(f"wrote {waiting} messages still waiting at the stop")


def _fail(message):
    print(f"[recorder] error: {message}", file=sys.stderr, flush=True)
    return 1


def _close(node, bag_dir, status):
    """Close the bag and the node; returns the exit status (1 if closing failed)."""
    recorded_frames = node.frames.run is not None
    if recorded_frames:
        node.writer.custom_data.update(zip(FRAME_ACCOUNTING_KEYS, (
            node._frame_topic, str(node.frames.gaps), str(node.frames.lost)), strict=True))
    for sequence in node.sequences:
        node.writer.custom_data.update(sequence.custom_data())
    try:
        node.writer.close()
    except (OSError, ValueError) as exc:
        if status == 0:
            status = _fail(f"cannot finish bag '{bag_dir}': {exc.strerror or exc}")
    node.close_sequenced()
    node.destroy_node()
    # Logged after destroy_node: the node's /rosout publisher may already be unusable.
    missing = f"; {node._frame_topic}: {node.frames.summary()}" if recorded_frames else ""
    missing += "".join(f"; {s.topic}: {s.summary()}" for s in node.sequences)
    rclpy.logging.get_logger("rosbag2_recorder").info(
        f"Recording stopped: {node.writer.message_count} messages in "
        f"'{node.writer.bag_dir}'{missing}")
    return status


def main(argv=None):
    argv = sys.argv if argv is None else argv
    own_args, ros_args = split_ros_args(argv[1:])
    args = parse_args(own_args)
    bag_dir = args.output or default_bag_name()
    selection = TopicSelection(args.topics, args.all, args.regex, args.exclude_regex,
                               args.include_hidden_topics)
    os.environ.setdefault(*PUBLICATION_MODE)
    rclpy.init(args=[argv[0], *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    stop = stop_on_signals("recorder")
    node = None
    status = 0
    try:
        node = Recorder(selection, lambda **kw: BagWriter(
            bag_dir, compression=args.compression, **kw), stop)
        spin(node, stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (FileExistsError, ValueError, InvalidParameterTypeException) as exc:
        status = _fail(str(exc))
    except OSError as exc:
        status = _fail(f"cannot write bag '{bag_dir}': {exc.strerror or exc}")
    finally:
        if node is not None:
            status = _close(node, bag_dir, status)
        rclpy.try_shutdown()
    return status


if __name__ == "__main__":
    sys.exit(main())
