#!/usr/bin/env python3
"""Throughput of the pushlearn_bag recorder on push-task traffic.

This process publishes, per frame, a world_state (pushlearn_msgs/WorldState of about 2 KB),
an actuator_command, a prediction (WorldState) and scene_markers (MarkerArray), at a fixed
frame rate (default 1 kHz) and then as fast as it can, to a `recorder` running in its own
process. Afterwards it compares the publisher's counts with the bag's and prints messages/s,
MB/s of message payload recorded, MB/s written (compressed bag file size) and the number of
dropped messages per run.

Usage (after scripts/setup.sh; source scripts/env.sh):
    python scripts/bench/bench_recorder.py [--seconds 5] [--rate 1000] [--out FILE.json]
"""

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_sim import _lock_domain
from pushlearn_cli.ament_index import executable_path

TOPICS = ("/world_state", "/actuator_command", "/prediction", "/scene_markers")


def traffic_messages():
    """One frame of push-task traffic: world state (~2 KB), command, prediction, markers."""
    from geometry_msgs.msg import Vector3
    from visualization_msgs.msg import Marker, MarkerArray

    from pushlearn_msgs.msg import ActuatorCommand, Contact, ModelState, WorldState

    state = WorldState(run=1)
    state.header.frame_id = "world"
    state.models = [ModelState(name=f"object_{i}", id=i, shape=i % 2,
                               scale=Vector3(x=0.1, y=0.1, z=0.1)) for i in range(11)]
    state.contacts = [Contact(object_a="actuator", object_b=f"object_{i}") for i in range(3)]
    command = ActuatorCommand(cmd=ActuatorCommand.MOVE, direction=Vector3(x=1.0))
    markers = MarkerArray(markers=[Marker(ns="objects", id=i, type=Marker.CUBE)
                                   for i in range(3)])
    return state, command, markers


def publish_run(node, publishers, frames_per_s, seconds):
    """Publish frames at `frames_per_s` (0: as fast as possible) for `seconds`; returns the
    number of frames published."""
    from rclpy.serialization import serialize_message

    state, command, markers = traffic_messages()
    pub_state, pub_command, pub_prediction, pub_markers = publishers
    command_bytes, marker_bytes = serialize_message(command), serialize_message(markers)
    start = time.monotonic()
    frame = 0
    while True:
        now = time.monotonic()
        if now - start >= seconds:
            return frame
        if frames_per_s:
            due = start + frame / frames_per_s
            if due > now:
                time.sleep(due - now)
        state.frame = frame
        state.header.stamp.sec, state.header.stamp.nanosec = divmod(frame * 1_000_000,
                                                                    1_000_000_000)
        data = serialize_message(state)
        pub_state.publish(data)
        pub_command.publish(command_bytes)
        pub_prediction.publish(data)
        pub_markers.publish(marker_bytes)
        frame += 1


def one_run(label, frames_per_s, seconds, workdir):
    import rclpy
    from pushlearn_bag.reader import read_raw
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rclpy.serialization import serialize_message
    from visualization_msgs.msg import MarkerArray

    from pushlearn_msgs.msg import ActuatorCommand, WorldState

    bag_dir = Path(workdir) / label
    log = open(Path(workdir) / f"{label}.log", "wb")
    recorder = subprocess.Popen(
        [executable_path("pushlearn_bag", "recorder"), *TOPICS, "-o", str(bag_dir)],
        stdout=log, stderr=subprocess.STDOUT)
    node = rclpy.create_node("bench_recorder_publisher")
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    types = (WorldState, ActuatorCommand, WorldState, MarkerArray)
    publishers = [node.create_publisher(t, name, qos)
                  for t, name in zip(types, TOPICS, strict=True)]
    deadline = time.monotonic() + 30
    while any(p.get_subscription_count() == 0 for p in publishers):
        if time.monotonic() > deadline or recorder.poll() is not None:
            recorder.kill()
            sys.exit(f"recorder did not subscribe (log: {log.name})")
        time.sleep(0.05)
    time.sleep(0.5)
    started = time.monotonic()
    frames = publish_run(node, publishers, frames_per_s, seconds)
    elapsed = time.monotonic() - started
    time.sleep(1.0)
    recorder.send_signal(signal.SIGINT)
    recorder.wait(timeout=30)
    node.destroy_node()
    counts = dict.fromkeys(TOPICS, 0)
    payload = 0
    for raw in read_raw(bag_dir):
        counts[raw.topic] += 1
        payload += len(raw.data)
    published = 4 * frames
    recorded = sum(counts.values())
    size = sum(f.stat().st_size for f in bag_dir.glob("*.mcap"))
    state_bytes = len(serialize_message(traffic_messages()[0]))
    return {
        "run": label, "target_frames_per_s": frames_per_s or "max", "seconds": round(elapsed, 3),
        "frames": frames, "frames_per_s": round(frames / elapsed, 1),
        "published": published, "recorded": recorded, "dropped": published - recorded,
        "recorded_per_topic": counts, "messages_per_s": round(recorded / elapsed, 1),
        "bag_mb": round(size / 1e6, 3), "mb_per_s": round(size / 1e6 / elapsed, 3),
        "payload_mb_per_s": round(payload / 1e6 / elapsed, 3),
        "world_state_bytes": state_bytes, "recorder_exit": recorder.returncode,
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--rate", type=float, default=1000.0, help="frames per second")
    parser.add_argument("--out", default="", help="write the results as JSON to this file")
    args = parser.parse_args()

    domain, lock = _lock_domain()
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    import rclpy

    rclpy.init()
    results = []
    try:
        with tempfile.TemporaryDirectory(prefix="bench_recorder_") as workdir:
            for label, rate in (("fixed_rate", args.rate), ("max_rate", 0.0)):
                result = one_run(label, rate, args.seconds, workdir)
                results.append(result)
                print(f"{label:10s} target {result['target_frames_per_s']!s:>6} frames/s: "
                      f"{result['frames_per_s']:8.1f} frames/s, "
                      f"{result['messages_per_s']:8.1f} msgs/s recorded, "
                      f"{result['payload_mb_per_s']:6.2f} MB/s of messages, "
                      f"{result['mb_per_s']:6.2f} MB/s written, "
                      f"dropped {result['dropped']} of {result['published']}", flush=True)
    finally:
        rclpy.try_shutdown()
        lock.close()
    if args.out:
        Path(args.out).write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
