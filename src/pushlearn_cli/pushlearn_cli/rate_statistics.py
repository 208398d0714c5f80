"""Message-rate statistics of `ros2 topic hz`, computed and printed as ros2cli Jazzy does:
over a window of the last N inter-arrival intervals, a report at most once per second of
message time. `summarize` is shared with `topic delay`."""

import math
from collections import deque

DEFAULT_WINDOW_SIZE = 10000
REPORT_PERIOD_NS = 1_000_000_000


def summarize(values):
    """(mean, min, max, population std dev, count) of a non-empty sequence."""
    n = len(values)
    mean = sum(values) / n
    std_dev = math.sqrt(sum((x - mean) ** 2 for x in values) / n)
    return mean, min(values), max(values), std_dev, n


class RateStatistics:
    """Arrival times (ns) in, rate/min/max/std-dev of the intervals out."""

    def __init__(self, window_size=DEFAULT_WINDOW_SIZE):
        if window_size < 1:
            raise ValueError(f"window size must be at least 1, got {window_size}")
        self.intervals = deque(maxlen=window_size)
        self.last_arrival_ns = None
        self.last_report_ns = None

    def add(self, arrival_ns):
        """Record one message received at `arrival_ns`. A clock at zero or going backwards
        (simulated time reset) clears the history instead; returns True when that discarded
        recorded intervals."""
        if arrival_ns == 0 or (self.last_arrival_ns is not None
                               and arrival_ns < self.last_arrival_ns):
            discarded = bool(self.intervals)
            self.intervals.clear()
            self.last_arrival_ns = None
            self.last_report_ns = None
            return discarded
        if self.last_arrival_ns is not None:
            self.intervals.append(arrival_ns - self.last_arrival_ns)
        self.last_arrival_ns = arrival_ns
        return False

    def statistics(self):
        """(rate Hz, min s, max s, std dev s, window) of the intervals, None without any."""
        if not self.intervals:
            return None
        mean, minimum, maximum, std_dev, n = summarize(self.intervals)
        rate = 1e9 / mean if mean > 0 else 0.0
        return rate, minimum * 1e-9, maximum * 1e-9, std_dev * 1e-9, n

    def report(self):
        """The statistics when a report is due: the first call with intervals only starts
        the clock; later ones report once the newest message is >= 1 s (message time)
        after the previous report. None otherwise."""
        if not self.intervals:
            return None
        if self.last_report_ns is None:
            self.last_report_ns = self.last_arrival_ns
            return None
        if self.last_arrival_ns < self.last_report_ns + REPORT_PERIOD_NS:
            return None
        self.last_report_ns = self.last_arrival_ns
        return self.statistics()


def format_statistics(statistics):
    """The two lines ros2cli prints for one report."""
    rate, min_s, max_s, std_s, window = statistics
    return (f"average rate: {rate:.3f}\n"
            f"\tmin: {min_s:.3f}s max: {max_s:.3f}s std dev: {std_s:.5f}s window: {window}")
