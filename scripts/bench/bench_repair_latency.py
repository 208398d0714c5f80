#!/usr/bin/env python3
"""How long a reliable reader that missed samples waits for their repair, per Fast DDS profile.

A subscriber process (reliable, KEEP_LAST 1,000, as the recorder) is stopped with SIGSTOP while
a publisher sends a burst of small messages over UDPv4 (its socket's receive buffer overflows
and the kernel drops the rest); after SIGCONT the time until every message of the burst has
arrived is printed. Small messages, as the model node's commands and predictions: Fast DDS
then sends no heartbeat with the data, and the reader asks for what it missed only at the
writer's periodic heartbeat (heartbeatPeriod).

    python scripts/bench/bench_repair_latency.py [--profile FILE ...] [--tries N]
        [--messages N] [--size BYTES]

Each --profile is loaded through FASTRTPS_DEFAULT_PROFILES_FILE ('' for the Fast DDS defaults);
default: the defaults and pushlearn_common's lockstep_fastdds.xml. Needs an unused
ROS_DOMAIN_ID (export one).
"""

import argparse
import os
import signal
import subprocess
import sys
import time

import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                 reliability=ReliabilityPolicy.RELIABLE)
TOPIC = "/repair_probe"
INDEX_DIGITS = 6
MATCH_TIMEOUT = 30.0  # s
SETTLE = 1.0  # s after matching before the reader is stopped (its discovery traffic done)
STOPPED_AFTER_BURST = 0.5  # s the reader stays stopped after the last sample


def subscribe(count: int):
    """The reader: prints 'ready', then the wall time at which it had all ``count``."""
    rclpy.init()
    node = rclpy.create_node("repair_probe_reader")
    received, complete = set(), []

    def on_message(message):
        received.add(int(message.data[:INDEX_DIGITS]))
        if len(received) == count and not complete:
            complete.append(time.time())

    node.create_subscription(String, TOPIC, on_message, QOS)
    print("ready", flush=True)
    while not complete:
        rclpy.spin_once(node, timeout_sec=0.01)
    print(complete[0], flush=True)


def repair_time(profile: str, count: int, size: int) -> float:
    """Seconds from SIGCONT of the stopped reader until it had the whole burst."""
    env = dict(os.environ, FASTDDS_BUILTIN_TRANSPORTS="UDPv4")
    env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
    if profile:
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = profile
    reader = subprocess.Popen([sys.executable, __file__, "--reader", str(count)], env=env,
                              stdout=subprocess.PIPE, text=True)
    writer = subprocess.run([sys.executable, __file__, "--writer", str(count), str(size),
                             str(reader.pid)], env=env, capture_output=True, text=True,
                            check=True)
    done = float(reader.communicate(timeout=MATCH_TIMEOUT)[0].split()[-1])
    return done - float(writer.stdout.split()[-1])


def publish(count: int, size: int, reader_pid: int):
    """The writer: the burst while the reader is stopped; prints the time of its SIGCONT."""
    rclpy.init()
    node = rclpy.create_node("repair_probe_writer")
    publisher = node.create_publisher(String, TOPIC, QOS)
    deadline = time.monotonic() + MATCH_TIMEOUT
    while publisher.get_subscription_count() == 0:
        if time.monotonic() > deadline:
            sys.exit("bench_repair_latency: the reader did not match")
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(SETTLE)
    os.kill(reader_pid, signal.SIGSTOP)
    for index in range(count):
        publisher.publish(String(data=f"{index:0{INDEX_DIGITS}d}" + "x" * size))
    time.sleep(STOPPED_AFTER_BURST)
    print(time.time(), flush=True)
    os.kill(reader_pid, signal.SIGCONT)
    deadline = time.monotonic() + MATCH_TIMEOUT
    while publisher.get_subscription_count() and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)  # serve the repair until the reader is gone


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if args and args[0] == "--reader":
        subscribe(int(args[1]))
        return 0
    if args and args[0] == "--writer":
        publish(int(args[1]), int(args[2]), int(args[3]))
        return 0
    from pushlearn_common.dds_profiles import LOCKSTEP_PROFILE

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", action="append", default=None,
                        help="Fast DDS profile file ('' = defaults); repeatable")
    parser.add_argument("--tries", type=int, default=3)
    parser.add_argument("--messages", type=int, default=900)
    parser.add_argument("--size", type=int, default=200, help="payload bytes per message")
    options = parser.parse_args(args)
    profiles = options.profile if options.profile is not None else ["", str(LOCKSTEP_PROFILE)]
    for profile in profiles:
        times = [repair_time(profile, options.messages, options.size)
                 for _ in range(options.tries)]
        print(f"{profile or 'Fast DDS defaults'}: {options.messages} messages of "
              f"{options.size} B complete {', '.join(f'{t:.3f}' for t in times)} s after "
              "SIGCONT")
    return 0


if __name__ == "__main__":
    sys.exit(main())
