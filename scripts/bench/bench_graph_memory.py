#!/usr/bin/env python3
"""Memory of the lock-step graph's processes over a long run: sim_node, model_node (gating)
and the recorder in the loop (as the evaluation scripts run them) driven through 150-frame
pushes; VmRSS of each process every ``--every`` s, and the slope (MB/min) of a least-squares
line through the samples taken after ``--warm-up`` s.

    source scripts/env.sh && python scripts/bench/bench_graph_memory.py [--frames 200000]
        [--every 15] [--warm-up 30] [--out FILE.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

from bench_graph import Graph, drive_segments
from bench_sim import _lock_domain
from pushlearn_cli.ament_index import executable_path


def rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as status:
        for line in status:
            if line.startswith("VmRSS"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=200_000)
    parser.add_argument("--every", type=float, default=15.0, help="s between samples")
    parser.add_argument("--warm-up", type=float, default=30.0,
                        help="s of samples left out of the slope")
    parser.add_argument("--out", help="write the samples and slopes to this JSON file")
    args = parser.parse_args(argv)
    domain, lock = _lock_domain()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    samples, done = [], threading.Event()
    with tempfile.TemporaryDirectory(prefix="bench_memory_") as tmp:
        graph = Graph(Path(tmp), env)
        try:
            graph.start("sim", [executable_path("pushlearn_sim", "sim_node"), "--ros-args",
                                "-p", "command_timeout:=0.0", "-p", "wait_for_recorder:=true",
                                "--log-level", "warn"])
            graph.start("model", [executable_path("pushlearn_models", "model_node"),
                                  "--ros-args", "-p", "model:=gating", "-p", "preset:=default"])
            graph.start("recorder", [executable_path("pushlearn_bag", "recorder"), "-a", "-o",
                                     str(Path(tmp) / "bag"), "--ros-args", "-p",
                                     "progress:=true"])
            graph.wait_log("recorder", "Recording to")
            time.sleep(1.0)

            def sample():
                started = time.monotonic()
                while not done.wait(0 if not samples else args.every):
                    samples.append((time.monotonic() - started,
                                    {n: rss_mb(p.pid) for n, p in graph.procs.items()}))

            sampler = threading.Thread(target=sample, daemon=True)
            sampler.start()
            drive_segments(args.frames, 1, env)
            done.set()
            sampler.join()
        finally:
            done.set()
            graph.stop_all()
            lock.close()
    slopes = {}
    for name in ("sim", "model", "recorder"):
        points = [(t / 60.0, r[name]) for t, r in samples if t >= args.warm_up]
        if len(points) >= 2:
            slopes[name] = statistics.linear_regression(*zip(*points, strict=True)).slope
    for t, r in samples:
        print(f"{t:7.0f} s  " + "  ".join(f"{n} {v:.1f} MB" for n, v in r.items()))
    print("slope after the warm-up (MB/min): " +
          ", ".join(f"{n} {s:.3f}" for n, s in slopes.items()), flush=True)
    if args.out:
        Path(args.out).write_text(json.dumps({"samples": samples, "slopes_mb_per_min": slopes,
                                              "frames": args.frames}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
