"""player: republishes the messages of a rosbag2 MCAP bag with their original timing
(like `ros2 bag play`).

    player BAG [-r|--rate R] [--clock [HZ]] [-l|--loop] [-m|--remap FROM:=TO ...]
           [--topics T ...] [-d|--delay S] [--wait-for-subscribers [TIMEOUT]] [--ros-args ...]

Message i is published at wall time  start + (log_time_i - log_time_0) / R.  With --clock,
/clock (rosgraph_msgs/Clock) carries the bag time at HZ (default 40) while playing.
Publishers use the reliability and durability the original publishers offered.
--wait-for-subscribers (a pushlearn addition) holds playback until every played topic has a
subscriber, or TIMEOUT (default 10 s) has passed, so that no message goes out unheard.

BAG is a bag directory or a single .mcap file. Every chunk's CRC is checked before playing:
a bag with damaged chunks is refused (exit 1, one line per damaged chunk with its log-time
range and message count) unless --skip-damaged, which plays the intact chunks only and says
how many messages it skipped. An unfinished bag (recorder killed) plays what can be read,
with a warning; an empty bag says so and exits 0.
"""

import argparse
import sys
import time

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rosgraph_msgs.msg import Clock

from pushlearn_bag.cli_args import split_ros_args
from pushlearn_bag.reader import ReadReport, bag_info, message_class, read_raw

PUBLISHER_DEPTH = 1000
MAX_SLEEP_S = 0.05
SETTLE_S = 0.3
ACK_TIMEOUT_S = 2.0


def parse_remaps(pairs):
    """['/a:=/b', ...] -> {'/a': '/b'}; ValueError on a malformed pair."""
    remaps = {}
    for pair in pairs:
        source, sep, target = pair.partition(":=")
        if not sep or not source or not target:
            raise ValueError(f"remap must look like FROM:=TO, got {pair!r}")
        remaps[_absolute(source)] = _absolute(target)
    return remaps


def _absolute(topic):
    return topic if topic.startswith("/") else "/" + topic


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="player", description="Play back a rosbag2 bag.")
    parser.add_argument("bag", help="bag directory or .mcap file")
    parser.add_argument("-r", "--rate", type=float, default=1.0, help="playback rate factor")
    parser.add_argument("--clock", nargs="?", type=float, const=40.0, default=0.0,
                        metavar="HZ", help="publish /clock at HZ (default 40)")
    parser.add_argument("-l", "--loop", action="store_true", help="play the bag repeatedly")
    parser.add_argument("-m", "--remap", nargs="+", default=[], metavar="FROM:=TO",
                        help="topic remappings")
    parser.add_argument("--topics", nargs="+", default=None, metavar="T",
                        help="play only these topics")
    parser.add_argument("-d", "--delay", type=float, default=0.0,
                        help="seconds to wait before each pass through the bag")
    parser.add_argument("--wait-for-subscribers", nargs="?", type=float, const=10.0,
                        default=0.0, metavar="TIMEOUT",
                        help="wait up to TIMEOUT s (default 10) for a subscriber on every topic")
    parser.add_argument("--skip-damaged", action="store_true",
                        help="play the intact chunks of a bag with damaged chunks")
    args = parser.parse_args(argv)
    if args.rate <= 0:
        parser.error("--rate must be positive")
    if min(args.clock, args.delay, args.wait_for_subscribers) < 0:
        parser.error("--clock, --delay and --wait-for-subscribers must not be negative")
    try:
        args.remap = parse_remaps(args.remap)
    except ValueError as exc:
        parser.error(str(exc))
    if args.topics is not None:
        args.topics = [_absolute(t) for t in args.topics]
    return args


def playback_qos(offered):
    """Publisher QoS from the stored offered profiles (mappings): reliable / transient-local
    only when every original publisher was."""
    reliable = all(p.get("reliability") in ("reliable", 1) for p in offered)
    transient = bool(offered) and all(
        p.get("durability") in ("transient_local", 1) for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=PUBLISHER_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if transient else DurabilityPolicy.VOLATILE)


class Player(Node):
    """Publishes one bag's messages on their (remapped) topics in log-time order."""

    def __init__(self, args, info):
        super().__init__("rosbag2_player")
        self._args = args
        self.report = ReadReport()
        self._publishers_by_topic = {}
        for topic in info.topics:
            if args.topics is not None and topic.name not in args.topics:
                continue
            target = args.remap.get(topic.name, topic.name)
            try:
                cls = message_class(topic.type_name)
            except (ImportError, AttributeError, ValueError) as exc:
                self.get_logger().warning(f"Not playing '{topic.name}': type "
                                          f"{topic.type_name} is not available ({exc})")
                continue
            self._publishers_by_topic[topic.name] = self.create_publisher(
                cls, target, playback_qos(topic.offered_qos_profiles))
            self.get_logger().info(f"Playing '{topic.name}' on '{target}' "
                                   f"({topic.type_name}, {topic.message_count} messages)")
        self._clock = self.create_publisher(Clock, "/clock", 10) if args.clock else None
        self._last_clock = float("-inf")
        self.published = 0

    def wait_for_subscribers(self, timeout_s):
        """Block until every publisher has a subscriber (True) or `timeout_s` passed (False)."""
        deadline = time.monotonic() + timeout_s
        while rclpy.ok() and time.monotonic() < deadline:
            if all(p.get_subscription_count() > 0 for p in self._publishers_by_topic.values()):
                time.sleep(SETTLE_S)  # let the subscribers' side of the match complete too
                return True
            time.sleep(MAX_SLEEP_S)
        return False

    def wait_for_acks(self, timeout_s=ACK_TIMEOUT_S):
        """Give reliable subscribers the chance to receive the last messages before exit."""
        for publisher in self._publishers_by_topic.values():
            publisher.wait_for_all_acked(Duration(seconds=timeout_s))

    def play_once(self):
        """Play the bag from start to end; returns False if ROS was shut down meanwhile."""
        wall_start = None
        bag_start = 0
        self.report = ReadReport()
        for raw in read_raw(self._args.bag, list(self._publishers_by_topic),
                            skip_damaged=self._args.skip_damaged, allow_unfinished=True,
                            report=self.report):
            if wall_start is None:
                wall_start, bag_start = time.monotonic(), raw.log_time_ns
            due = wall_start + (raw.log_time_ns - bag_start) / 1e9 / self._args.rate
            if not self._wait_until(due, wall_start, bag_start):
                return False
            self._publishers_by_topic[raw.topic].publish(raw.data)
            self.published += 1
        return rclpy.ok()

    def _wait_until(self, due, wall_start, bag_start):
        """Sleep until monotonic time `due`, publishing /clock on the way when asked."""
        clock_period = 1.0 / self._args.clock if self._clock else None
        while True:
            if not rclpy.ok():
                return False
            now = time.monotonic()
            if self._clock and now - self._last_clock >= clock_period:
                self._last_clock = now
                self._publish_clock(bag_start + int((now - wall_start) * self._args.rate * 1e9))
            remaining = due - now
            if remaining <= 0:
                return True
            step = min(remaining, MAX_SLEEP_S, clock_period or MAX_SLEEP_S)
            time.sleep(step)

    def _publish_clock(self, bag_time_ns):
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(bag_time_ns, 1_000_000_000)
        self._clock.publish(msg)


def _error(message):
    print(f"[player] error: {message}", file=sys.stderr, flush=True)
    return 1


def _warn(message):
    print(f"[player] warning: {message}", file=sys.stderr, flush=True)


def open_bag(args):
    """The verified BagInfo of the bag to play, or the exit status when it cannot be played
    (damaged without --skip-damaged, unreadable); warnings for what will be left out."""
    try:
        info = bag_info(args.bag, verify=True)
    except (OSError, ValueError, KeyError) as exc:
        return _error(f"cannot open bag: {exc}")
    for name, chunk in info.damaged:
        if args.skip_damaged:
            _warn(f"skipping damaged {chunk.describe()} ({name})")
        else:
            _error(f"damaged {chunk.describe()} ({name})")
    if info.damaged and not args.skip_damaged:
        return _error(f"{args.bag}: {len(info.damaged)} damaged chunk(s); pass "
                      "--skip-damaged to play the intact ones")
    for name, count in info.unfinished:
        _warn(f"{name} is unfinished (recorder stopped without closing it): playing its "
              f"{count} readable messages; run `ros2 bag reindex` to repair it")
    return info


def main(argv=None):
    argv = sys.argv if argv is None else argv
    own_args, ros_args = split_ros_args(argv[1:])
    args = parse_args(own_args)
    info = open_bag(args)
    if isinstance(info, int):
        return info
    if sum(t.message_count for t in info.topics) == 0:
        print(f"[player] {args.bag}: the bag holds no messages; nothing to play",
              file=sys.stderr)
        return 0
    rclpy.init(args=[argv[0], *ros_args])
    node = None
    try:
        node = Player(args, info)
        if args.wait_for_subscribers and not node.wait_for_subscribers(
                args.wait_for_subscribers):
            node.get_logger().warning("Not every topic has a subscriber; playing anyway")
        while True:
            time.sleep(args.delay)  # before each pass, as rosbag2's --delay
            if not node.play_once() or not args.loop:
                break
        if rclpy.ok():
            node.wait_for_acks()
            skipped = node.report.skipped_messages
            node.get_logger().info(
                f"Playback finished: {node.published} messages published" +
                (f", {skipped} messages of {len(node.report.skipped)} damaged chunk(s) "
                 "skipped" if node.report.skipped else ""))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except _rclpy.RCLError:
        # Ctrl-C shuts the context down inside an rcl call (e.g. while the publishers are
        # created): that ends the playback like the signal itself; other errors propagate.
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
