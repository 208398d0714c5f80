"""`ros2 topic delay <topic>`: the delay from a message's header.stamp to its arrival,
printed once per second as ros2cli Jazzy's ros2topic/verb/delay.py does (the first message
only starts the window; 'no new messages' when none arrived since the last report)."""

from collections import deque

import rclpy
from rclpy.qos import qos_profile_sensor_data
from rclpy.time import Time

from pushlearn_cli.errors import CliError
from pushlearn_cli.graph import CliNode, discovered_topic_type, expand_name
from pushlearn_cli.interface_types import import_interface
from pushlearn_cli.rate_statistics import summarize
from pushlearn_cli.verbs import Verb, int_at_least

DEFAULT_WINDOW_SIZE = 10000
NO_NEW_MESSAGES = "no new messages"


def add_direct_node_arguments(parser):
    """ros2cli's DirectNode options: --spin-time (accepted; the topic is waited for instead)
    and -s/--use-sim-time (the CLI node's clock follows /clock)."""
    parser.add_argument("--spin-time", type=float, default=0.5,
                        help="Spin time in seconds to wait for discovery (accepted for "
                             "compatibility: the topic's discovery is waited for)")
    parser.add_argument("-s", "--use-sim-time", action="store_true",
                        help="Enable ROS simulation time")


class DelayStatistics:
    """Delays (ns) of the last `window_size` messages after the first."""

    def __init__(self, window_size=DEFAULT_WINDOW_SIZE):
        if window_size < 1:
            raise ValueError(f"window size must be at least 1, got {window_size}")
        self.delays = deque(maxlen=window_size)
        self.first_ns = None
        self.last_arrival_ns = None
        self.reported_arrival_ns = None

    def add(self, arrival_ns, stamp_ns):
        """Record a message stamped `stamp_ns` arriving at `arrival_ns`; a clock at zero
        clears the window (returns True when that discarded delays), one before the first
        arrival restarts it."""
        if arrival_ns == 0:
            discarded = bool(self.delays)
            self.delays.clear()
            return discarded
        if self.first_ns is None or self.first_ns > arrival_ns:
            self.first_ns = arrival_ns
            self.delays.clear()
        else:
            self.delays.append(arrival_ns - stamp_ns)
        self.last_arrival_ns = arrival_ns
        return False

    def report(self):
        """None before the first delay; NO_NEW_MESSAGES when nothing arrived since the last
        report; else (mean, min, max, std dev) in s and the window size."""
        if not self.delays:
            return None
        if self.last_arrival_ns == self.reported_arrival_ns:
            return NO_NEW_MESSAGES
        self.reported_arrival_ns = self.last_arrival_ns
        mean, minimum, maximum, std_dev, n = summarize(self.delays)
        return mean * 1e-9, minimum * 1e-9, maximum * 1e-9, std_dev * 1e-9, n


def format_delay(report):
    """ros2cli's two lines for one report (or its 'no new messages')."""
    if report == NO_NEW_MESSAGES:
        return report
    mean, minimum, maximum, std_dev, window = report
    return (f"average delay: {mean:.3f}\n"
            f"\tmin: {minimum:.3f}s max: {maximum:.3f}s std dev: {std_dev:.5f}s window: {window}")


def _add_arguments(parser):
    parser.add_argument("topic", help="Topic name to calculate the delay for")
    parser.add_argument("--window", "-w", type=int_at_least(1, "positive_int"),
                        default=DEFAULT_WINDOW_SIZE,
                        help="window size, in # of messages, for calculating rate, "
                             f"string to (default: {DEFAULT_WINDOW_SIZE})")
    add_direct_node_arguments(parser)


def _main(args):
    statistics = DelayStatistics(args.window)
    with CliNode("delay", use_sim_time=args.use_sim_time) as node:
        topic = expand_name(node, args.topic)
        message_class = import_interface(discovered_topic_type(node, topic, float("inf")), "msg")
        if "header" not in message_class.get_fields_and_field_types():
            raise CliError("msg does not have header")
        clock = node.get_clock()

        def on_message(message):
            if statistics.add(clock.now().nanoseconds,
                              Time.from_msg(message.header.stamp).nanoseconds):
                print("time has reset, resetting counters", flush=True)

        def on_timer():
            report = statistics.report()
            if report is not None:
                print(format_delay(report), flush=True)

        node.create_subscription(message_class, topic, on_message, qos_profile_sensor_data)
        node.create_timer(1.0, on_timer)
        while True:
            rclpy.spin_once(node, timeout_sec=0.1)


DELAY = Verb("Display delay of topic from timestamp in header", _add_arguments, _main)
