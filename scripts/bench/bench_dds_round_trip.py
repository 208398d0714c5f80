#!/usr/bin/env python3
"""DDS round trip, one process sending a std_msgs/String and waiting for its echo from another.

    python bench_dds_round_trip.py echo [--seconds S]
    python bench_dds_round_trip.py ping [--count N] [--warmup W]

``echo`` answers every message on ``rtt_ping`` with the same data on ``rtt_pong`` until S
seconds have passed; ``ping`` waits for the echo to be matched, sends W unmeasured messages,
then N measured ones, one at a time, and prints one JSON line: the median, 10th and 90th
percentile round trip in ms and the count of echoes that never came (1 s timeout each).
Both sides use reliable QoS, depth 10, as the lock-step nodes do. Where they run (one host's
loopback, or two network namespaces) is the caller's choice: ``scripts/multihost.sh
--round-trip`` runs both cases in one go.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import rclpy
from std_msgs.msg import String

TIMEOUT = 1.0  # s to wait for one echo


def echo(seconds: float) -> int:
    node = rclpy.create_node("rtt_echo")
    pong = node.create_publisher(String, "rtt_pong", 10)
    node.create_subscription(String, "rtt_ping", pong.publish, 10)
    print("echoing", flush=True)
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.1)
    return 0


def ping(count: int, warmup: int) -> int:
    node = rclpy.create_node("rtt_ping")
    ping_pub = node.create_publisher(String, "rtt_ping", 10)
    answers = []
    node.create_subscription(String, "rtt_pong", lambda msg: answers.append(msg.data), 10)
    deadline = time.monotonic() + 30
    while ping_pub.get_subscription_count() == 0 or node.count_publishers("rtt_pong") == 0:
        if time.monotonic() > deadline:
            print("ping: no echo matched within 30 s", file=sys.stderr)
            return 1
        rclpy.spin_once(node, timeout_sec=0.05)
    times, lost = [], 0
    for i in range(warmup + count):
        key = str(i)
        sent = time.perf_counter()
        ping_pub.publish(String(data=key))
        while key not in answers and time.perf_counter() - sent < TIMEOUT:
            rclpy.spin_once(node, timeout_sec=TIMEOUT)
        if key not in answers:
            lost += i >= warmup
            continue
        answers.remove(key)
        if i >= warmup:
            times.append((time.perf_counter() - sent) * 1e3)
    deciles = statistics.quantiles(times, n=10)
    print(json.dumps({"round_trips": len(times), "lost": lost,
                      "median_ms": round(statistics.median(times), 3),
                      "p10_ms": round(deciles[0], 3), "p90_ms": round(deciles[-1], 3)}))
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("role", choices=("echo", "ping"))
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--count", type=int, default=2000)
    parser.add_argument("--warmup", type=int, default=100)
    args = parser.parse_args(argv)
    rclpy.init()
    try:
        return echo(args.seconds) if args.role == "echo" else ping(args.count, args.warmup)
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":
    sys.exit(main())
