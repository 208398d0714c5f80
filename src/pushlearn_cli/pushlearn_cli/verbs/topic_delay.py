"""`ros2 topic delay <topic>`: the delay from a message's header.stamp to its arrival,
printed once per second as ros2cli Jazzy's ros2topic/verb/delay.py does (the first message
only starts the window; 'no new messages' when none arrived since the last report)."""

from collections import deque

from rclpy.time import Time

from pushlearn_cli.errors import CliError
from pushlearn_cli.rate_statistics import summarize
from pushlearn_cli.verbs import Verb
from pushlearn_cli.verbs.topic_watch import (
    add_direct_node_arguments,
    add_window_argument,
    watch_topic,
)

DEFAULT_WINDOW_SIZE = 10000
NO_NEW_MESSAGES = "no new messages"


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
    add_window_argument(parser, DEFAULT_WINDOW_SIZE,
                        "window size, in # of messages, for calculating rate, string to")
    add_direct_node_arguments(parser)


def _require_header(message_class):
    if "header" not in message_class.get_fields_and_field_types():
        raise CliError("msg does not have header")


def _main(args):
    statistics = DelayStatistics(args.window)

    def on_message(now_ns, message):
        if statistics.add(now_ns, Time.from_msg(message.header.stamp).nanoseconds):
            print("time has reset, resetting counters", flush=True)

    def report(_now_ns):
        delay = statistics.report()
        if delay is not None:
            print(format_delay(delay), flush=True)

    watch_topic("delay", args, on_message, report, check_type=_require_header)


DELAY = Verb("Display delay of topic from timestamp in header", _add_arguments, _main)
