"""player: republishes the messages of a rosbag2 MCAP bag with their original timing
(like `ros2 bag play`).

    player BAG [-r|--rate R] [--clock [HZ]] [-l|--loop] [-m|--remap FROM:=TO ...]
           [--topics T ...] [-d|--delay S] [--wait-for-subscribers [TIMEOUT]] [--ros-args ...]

Message i is published at wall time  start + (log_time_i - log_time_0) / R.  With --clock,
/clock (rosgraph_msgs/Clock) carries the bag time at HZ (default 40) while playing.
Publishers use the reliability and durability the original publishers offered.
--wait-for-subscribers (a pushlearn addition) holds playback until every played topic has a
subscriber, or TIMEOUT (default 10 s) has passed, so that no message goes out unheard.
"""

import argparse
import sys
import time

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rosgraph_msgs.msg import Clock

from pushlearn_bag.cli_args import split_ros_args
from pushlearn_bag.reader import bag_info, message_class, read_raw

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
    parser.add_argument("bag", help="bag directory")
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

    def __init__(self, args):
        super().__init__("rosbag2_player")
        self._args = args
        info = bag_info(args.bag)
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
        for raw in read_raw(self._args.bag, list(self._publishers_by_topic)):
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


def main(argv=None):
    argv = sys.argv if argv is None else argv
    own_args, ros_args = split_ros_args(argv[1:])
    args = parse_args(own_args)
    try:
        bag_info(args.bag)
    except (OSError, ValueError, KeyError) as exc:
        print(f"[player] error: cannot open bag: {exc}", file=sys.stderr)
        return 1
    rclpy.init(args=[argv[0], *ros_args])
    node = None
    try:
        node = Player(args)
        if args.wait_for_subscribers and not node.wait_for_subscribers(
                args.wait_for_subscribers):
            node.get_logger().warning("Not every topic has a subscriber; playing anyway")
        while True:
            time.sleep(args.delay)  # before each pass, as rosbag2's --delay
            if not node.play_once() or not args.loop:
                break
        if rclpy.ok():
            node.wait_for_acks()
            node.get_logger().info(f"Playback finished: {node.published} messages published")
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
