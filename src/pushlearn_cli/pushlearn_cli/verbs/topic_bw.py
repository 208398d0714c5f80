"""`ros2 topic bw <topic>`: the bandwidth a topic uses, printed once per second as ros2cli
Jazzy's ros2topic/verb/bw.py does (serialized message sizes over a window of the last N
messages, divided by the time from the oldest of them to now)."""

import sys
from collections import deque

from pushlearn_cli.verbs import Verb
from pushlearn_cli.verbs.topic_watch import (
    add_direct_node_arguments,
    add_window_argument,
    watch_topic,
)

DEFAULT_WINDOW_SIZE = 100


class BandwidthStatistics:
    """Arrival times (ns) and serialized sizes (bytes) of the last `window_size` messages."""

    def __init__(self, window_size=DEFAULT_WINDOW_SIZE):
        if window_size < 1:
            raise ValueError(f"window size must be at least 1, got {window_size}")
        self.arrivals = deque(maxlen=window_size)

    def add(self, arrival_ns, size):
        self.arrivals.append((arrival_ns, size))

    def bandwidth(self, now_ns):
        """(bytes/s, messages, mean, min, max size) with at least two messages, else None;
        a clock at or before the oldest arrival (time reset) clears the window (None)."""
        if len(self.arrivals) < 2:
            return None
        oldest_ns = self.arrivals[0][0]
        if now_ns <= oldest_ns:
            print("WARNING: time is reset!", file=sys.stderr)
            self.arrivals.clear()
            return None
        sizes = [size for _, size in self.arrivals]
        total = sum(sizes)
        return (total / ((now_ns - oldest_ns) * 1e-9), len(sizes), total / len(sizes),
                min(sizes), max(sizes))


def format_bandwidth(bandwidth):
    """ros2cli's two lines, in B, KB or MB (powers of 1000) chosen by the rate."""
    bytes_per_s, count, *sizes = bandwidth
    if bytes_per_s < 1000:
        unit, scale, digits = "B", 1, 0
    elif bytes_per_s < 1000000:
        unit, scale, digits = "KB", 1000, 2
    else:
        unit, scale, digits = "MB", 1000000, 2
    rate, mean, minimum, maximum = (f"{value / scale:.{digits}f} {unit}"
                                    for value in (bytes_per_s, *sizes))
    return (f"{rate}/s from {count} messages\n"
            f"\tMessage size mean: {mean} min: {minimum} max: {maximum}")


def _add_arguments(parser):
    parser.add_argument("topic", help="Topic name to monitor for bandwidth utilization")
    add_window_argument(parser, DEFAULT_WINDOW_SIZE, "maximum window size, in # of messages, "
                        "for calculating rate", metavar="WINDOW")
    add_direct_node_arguments(parser)


def _main(args):
    statistics = BandwidthStatistics(args.window)

    def report(now_ns):
        bandwidth = statistics.bandwidth(now_ns)
        if bandwidth is not None:
            print(format_bandwidth(bandwidth), flush=True)

    watch_topic("bw", args, lambda now_ns, serialized: statistics.add(now_ns, len(serialized)),
                report, raw=True,
                subscribed=lambda topic: print(f"Subscribed to [{topic}]", flush=True))


BW = Verb("Display bandwidth used by topic", _add_arguments, _main)
