#!/usr/bin/env python3
"""End-to-end speed of pushlearn's ROS graph, each figure beside a reference of the same run.

1. Whole graph in lock-step: sim_node, model_node (gating, default preset; learns and
   predicts every frame, drives the actuator through its ``start_run`` service) and a
   recorder (``-a``) as separate processes; this process asks for 150-frame runs alternating
   (0, +0.5) and (0, -0.5) m/s — the trivial controller's motion in bench_sim.py — and times
   the world states. Reference: sim_node with bench_sim.py's trivial controller, measured
   just before on the same domain. Also checks that the bag holds every world state, command
   and prediction of the driven frames — once on the quiet machine, once with two CPU-bound
   busy loops per core running beside the graph (``--load-frames``), both with the recorder
   in the loop (sim_node ``wait_for_recorder:=true``, recorder ``progress:=true``), as the
   scripts that record evaluation bags run it.
2. ``scripts/demo.sh`` wall time (``--demo-repeats`` times), against the in-process harness on
   the same protocol and evaluation (``evaluate --simulate learning_curve`` with 1 fold, 5
   training runs: the same runs from the physics core, no ROS).
3. With ``--full``: ``scripts/reproduce.sh`` wall time against the in-process harness on the
   whole chapter-5 protocol (``evaluate --simulate`` every experiment, 20 folds, 5 repetitions).

    source scripts/env.sh && python scripts/bench/bench_graph.py [--out FILE.json]
        [--frames 1000] [--repeats 3] [--load-frames 5000] [--demo-repeats 1] [--skip-demo]
        [--full [--reproduce-limit 1800]]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import signal
import statistics
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_sim import _frame_offset, _lock_domain, _process_cpu_seconds, bench_lockstep
from pushlearn_cli.ament_index import executable_path

ROOT = Path(__file__).resolve().parents[2]
# the topics whose recorded messages the whole-graph run counts (check_bag)
RECORDED_TOPICS = ("/world_state", "/actuator_command", "/prediction")
SEGMENT = 150  # frames per start_run request (one push, thesis §5.2.1)
SPEED = 0.5  # m/s
FULL_PROTOCOL = ("learning_curve,fixed_training,online,two_objects,move_to_target,"
                 "move_to_target_jitter")


class Graph:
    """Processes in their own sessions, logs in ``logdir``, stopped with SIGINT (newest
    first), killed after 10 s."""

    def __init__(self, logdir: Path, env: dict):
        self.logdir, self.env, self.procs = logdir, env, {}

    def start(self, name: str, argv: list[str]):
        log = open(self.logdir / f"{name}.log", "wb")
        self.procs[name] = subprocess.Popen(argv, env=self.env, stdout=log,
                                            stderr=subprocess.STDOUT, start_new_session=True)

    def wait_log(self, name: str, text: str, timeout: float = 60.0):
        path, deadline = self.logdir / f"{name}.log", time.monotonic() + timeout
        while time.monotonic() < deadline:
            if text in path.read_text(errors="replace"):
                return
            if self.procs[name].poll() is not None:
                break
            time.sleep(0.1)
        raise RuntimeError(f"{name} did not report {text!r} (log: {path})")

    def cpu_seconds(self) -> dict[str, float]:
        """User + system CPU seconds used so far by each running process."""
        return {name: _process_cpu_seconds(proc.pid) for name, proc in self.procs.items()}

    def stop(self, name: str):
        proc = self.procs.pop(name)
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()

    def stop_all(self):
        for name in reversed(list(self.procs)):
            self.stop(name)


def drive_segments(frames: int, repeats: int, env: dict) -> dict:
    """Ask the model node for alternating 150-frame pushes until ``frames * repeats`` frames
    have passed; rates (frames/s) per window of ``frames`` frames, including the service
    round trips between pushes, and the median rate within the pushes."""
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    from pushlearn_msgs.msg import ActuatorCommand, WorldState
    from pushlearn_msgs.srv import StartRun

    os.environ["ROS_DOMAIN_ID"] = env["ROS_DOMAIN_ID"]
    rclpy.init()
    node = Node("bench_graph_driver")
    client = node.create_client(StartRun, "start_run")
    frame_at = _frame_offset()
    run_at = frame_at + 8
    arrivals: dict[int, float] = {}
    latest = {"frame": -1, "run": 0}

    def on_state(data):
        (frame,) = struct.unpack_from("<Q", data, frame_at)
        (run,) = struct.unpack_from("<I", data, run_at)
        arrivals.setdefault(frame, time.perf_counter())
        latest.update(frame=frame, run=run)

    # deep queue: under load this process may lag many frames behind the loop
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                     reliability=ReliabilityPolicy.RELIABLE)
    node.create_subscription(WorldState, "world_state", on_state, qos, raw=True)
    # the nodes' own executor: a Python executor here cost ~250 us of CPU per frame, taken
    # from the graph it measures (the 2 cores are shared by all four processes)
    executor = EventsExecutor()
    executor.add_node(node)

    def spin_until(condition, timeout: float, what: str):
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                raise RuntimeError(f"timed out waiting for {what}")
            executor.spin_once(timeout_sec=0.05)

    try:
        spin_until(lambda: client.service_is_ready() and latest["frame"] >= 0, 60.0,
                   "the model's start_run service and a world state")
        first = latest["frame"]
        # the frame seen first may have waited seconds for the service to be discovered: the
        # windows start with the first frame the first push answers
        arrivals.clear()
        needed = frames * repeats
        segments, sign = [], 1.0
        while latest["frame"] < first + needed:
            start = latest["frame"]
            request = StartRun.Request(mode=StartRun.Request.MODE_TRAIN,
                                       cmd=ActuatorCommand.MOVE, frames=SEGMENT,
                                       run=latest["run"], frame=start)
            request.direction.y = sign * SPEED
            future = client.call_async(request)
            spin_until(future.done, 30.0, "the start_run answer")
            if not future.result().success:
                raise RuntimeError(f"start_run refused: {future.result().message}")
            spin_until(lambda s=start: latest["frame"] >= s + SEGMENT, 60.0,
                       f"frames {start}..{start + SEGMENT}")
            segments.append((start, start + SEGMENT))
            sign = -sign
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    windows = [rate(arrivals, first + i * frames, first + (i + 1) * frames)
               for i in range(repeats)]
    in_push = [rate(arrivals, a, b) for a, b in segments]
    return {"rates": windows, "in_push_rates": in_push, "frames_seen": len(arrivals),
            "first_frame": first, "last_frame": max(arrivals)}


def rate(arrivals: dict[int, float], start: int, end: int) -> float:
    """Frames/s between the first frames seen at or after ``start`` and ``end``."""
    seen = sorted(arrivals)
    a = next(f for f in seen if f >= start)
    b = next((f for f in seen if f >= end), seen[-1])
    return (b - a) / (arrivals[b] - arrivals[a])


BUSY_LOOP = "while True: pass"
LOADS_PER_CORE = 2


def busy_loops(count: int) -> list[subprocess.Popen]:
    """``count`` CPU-bound processes (stopped by the caller)."""
    return [subprocess.Popen([sys.executable, "-c", BUSY_LOOP]) for _ in range(count)]


def bench_whole_graph(frames: int, repeats: int, env: dict, workdir: Path,
                      load: int = 0, in_loop: bool = True) -> dict:
    """The whole graph with the recorder in the loop (unless not ``in_loop``); ``load`` busy
    loops beside it."""
    graph = Graph(workdir, env)
    bag = workdir / f"bag_load{load}"
    loops = []
    try:
        graph.start("sim", [executable_path("pushlearn_sim", "sim_node"), "--ros-args",
                            "-p", "command_timeout:=0.0", "-p",
                            f"wait_for_recorder:={str(in_loop).lower()}",
                            "--log-level", "warn"])
        graph.start("model", [executable_path("pushlearn_models", "model_node"), "--ros-args",
                              "-p", "model:=gating", "-p", "preset:=default"])
        graph.start("recorder", [executable_path("pushlearn_bag", "recorder"), "-a",
                                 "-o", str(bag), "--ros-args", "-p",
                                 f"progress:={str(in_loop).lower()}"])
        graph.wait_log("recorder", "Recording to")
        # the recorder discovers the topics: a message published before it has subscribed
        # would be counted missing from the bag
        for topic in RECORDED_TOPICS:
            graph.wait_log("recorder", f"Subscribed to topic '{topic}'")
        loops = busy_loops(load)
        cpu_before = graph.cpu_seconds()
        result = drive_segments(frames, repeats, env)
        cpu_after = graph.cpu_seconds()
        driven = result["last_frame"] - result["first_frame"] + 1
        result["cpu_us_per_frame"] = {name: 1e6 * (cpu_after[name] - cpu_before[name]) / driven
                                      for name in cpu_after}
        result["load_average"] = os.getloadavg()[0]
    finally:
        for loop in loops:
            loop.kill()
            loop.wait()
        graph.stop_all()
    result["busy_loops"] = load
    result["recorded"] = recorded_frames(bag, result["first_frame"], result["last_frame"])
    return result


def recorded_frames(bag: Path, first: int, last: int) -> dict:
    """How many of the driven frames first..last the bag holds: world states of frames
    first..last, the commands answering first..last-1 (the simulator stepped on each) and
    the predictions of the frames first+1..last they lead to."""
    from pushlearn_bag.reader import read_raw
    from pushlearn_common.frame_peek import peek_run_frame
    from rclpy.serialization import deserialize_message

    from pushlearn_msgs.msg import ActuatorCommand

    frame_at = _frame_offset()
    seen = {"world_state": set(), "actuator_command": set(), "prediction": set()}
    messages = 0
    for raw in read_raw(bag):
        messages += 1
        topic = raw.topic.rsplit("/", 1)[-1]
        if topic == "world_state":
            seen[topic].add(struct.unpack_from("<Q", raw.data, frame_at)[0])
        elif topic == "actuator_command":
            seen[topic].add(deserialize_message(raw.data, ActuatorCommand).frame)
        elif topic == "prediction":
            seen[topic].add(peek_run_frame(raw.data)[1])
    wanted = {"world_state": range(first, last + 1), "actuator_command": range(first, last),
              "prediction": range(first + 1, last + 1)}
    result = {"messages": messages}
    for topic, frames in wanted.items():
        result[f"missing_{topic}"] = len(set(frames) - seen[topic])
        result[f"{topic}_expected"] = len(frames)
    result["missing_world_states"] = result["missing_world_state"]
    return result


def missing_text(recorded: dict) -> str:
    return ", ".join(f"{recorded[f'missing_{t}']} of {recorded[f'{t}_expected']} {t}"
                     for t in ("world_state", "actuator_command", "prediction"))


def timed(argv: list[str], log: Path, limit: float | None = None) -> tuple[float, bool]:
    """(wall time in s, finished) of a command, its output in ``log``; after ``limit`` s its
    process group gets SIGTERM (bash defers its own traps until a foreground child exits, so
    the child is signalled too; the graph scripts then stop every process they started).
    Raises when the command fails."""
    started = time.monotonic()
    with open(log, "wb") as handle:
        proc = subprocess.Popen(argv, stdout=handle, stderr=subprocess.STDOUT, cwd=ROOT,
                                start_new_session=True)
        try:
            code = proc.wait(timeout=limit)
        except subprocess.TimeoutExpired:
            elapsed = time.monotonic() - started
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait()
            return elapsed, False
        except BaseException:  # Ctrl-C / SIGTERM of this script: stop the job's group too
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait()
            raise
    if code:
        raise RuntimeError(f"{' '.join(argv[:2])} failed with status {code} (log: {log})")
    return time.monotonic() - started, True


def bench_job(name: str, graph_argv: list[str], inprocess_args: list[str], repeats: int,
              workdir: Path, limit: float | None = None) -> dict:
    """Wall time of a graph script and of the in-process harness on the same protocol; a
    graph run stopped at ``limit`` s is reported unfinished (and nothing more is run)."""
    graph, inprocess = [], []
    evaluate = [str(ROOT / "scripts" / "evaluate.sh"), *inprocess_args, "--workers", "2"]
    for i in range(repeats):
        out = workdir / f"{name}_{i}"
        seconds, finished = timed([*graph_argv, "--out", str(out / "graph")],
                                  workdir / f"{name}.log", limit)
        if not finished:
            print(f"[graph] {name}: stopped unfinished after {seconds:.0f} s",
                  file=sys.stderr, flush=True)
            return {"finished": False, "stopped_after_s": seconds}
        graph.append(seconds)
        inprocess.append(timed([*evaluate, "--out", str(out / "inprocess")],
                               workdir / f"{name}_inprocess.log")[0])
        print(f"[graph] {name} {i + 1}/{repeats}: {graph[-1]:.1f} s through the graph, "
              f"{inprocess[-1]:.1f} s in process", file=sys.stderr, flush=True)
    return {"finished": True, "graph_s": statistics.median(graph),
            "inprocess_s": statistics.median(inprocess), "graph_runs": graph,
            "inprocess_runs": inprocess}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=1000, help="frames per repetition")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--load-frames", type=int, default=5000,
                        help="frames of the loaded whole-graph run (0 = skip it)")
    parser.add_argument("--recorder-not-in-loop", action="store_true",
                        help="run the graph without wait_for_recorder (to see what the "
                             "recorder in the loop costs or saves)")
    parser.add_argument("--demo-repeats", type=int, default=1)
    parser.add_argument("--skip-demo", action="store_true")
    parser.add_argument("--full", action="store_true", help="also time scripts/reproduce.sh")
    parser.add_argument("--reproduce-limit", type=float, default=1800.0,
                        help="stop reproduce.sh after this many seconds (reported unfinished)")
    parser.add_argument("--out", help="write the figures to this JSON file")
    args = parser.parse_args(argv)
    if min(args.frames, args.repeats, args.demo_repeats) < 1:
        parser.error("--frames, --repeats and --demo-repeats must be >= 1")
    results = {"benchmark": "graph", "machine": platform.platform(), "cpus": os.cpu_count(),
               "recorder_in_loop": not args.recorder_not_in_loop,
               "load_average_start": os.getloadavg()[0]}
    domain, lock = _lock_domain()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    with tempfile.TemporaryDirectory(prefix="bench_graph_") as tmp:
        workdir = Path(tmp)
        try:
            reference = bench_lockstep("thesis", args.frames, args.repeats, env)
            in_loop = not args.recorder_not_in_loop
            whole = bench_whole_graph(args.frames, args.repeats, env, workdir,
                                      in_loop=in_loop)
            loaded = bench_whole_graph(args.load_frames, 1, env, workdir,
                                       LOADS_PER_CORE * (os.cpu_count() or 1), in_loop) \
                if args.load_frames else None
        finally:
            lock.close()
        results["lockstep"] = {
            "frames": args.frames, "repeats": args.repeats,
            "whole_graph_frames_per_s": statistics.median(whole["rates"]),
            "whole_graph_in_push_frames_per_s": statistics.median(whole["in_push_rates"]),
            "sim_controller_frames_per_s": statistics.median(reference["rates"]),
            "whole_graph_runs": whole["rates"], "sim_controller_runs": reference["rates"],
            "recorded": whole["recorded"], "driver_frames_seen": whole["frames_seen"],
            "loaded": None if loaded is None else {
                "busy_loops": loaded["busy_loops"], "load_average": loaded["load_average"],
                "frames_per_s": loaded["rates"][0], "recorded": loaded["recorded"],
                "driven_frames": loaded["last_frame"] - loaded["first_frame"] + 1},
            "driven_frames": whole["last_frame"] - whole["first_frame"] + 1,
            "cpu_us_per_frame": whole["cpu_us_per_frame"],
            "sim_controller_cpu_us_per_frame": {
                "sim": 1e6 * reference["sim_cpu_s_per_frame"],
                "controller": 1e6 * statistics.median(reference["cpu_s_per_frame"])}}
        lockstep = results["lockstep"]
        print(f"whole graph (sim + gating model + recorder): "
              f"{lockstep['whole_graph_frames_per_s']:.0f} frames/s "
              f"({lockstep['whole_graph_in_push_frames_per_s']:.0f} within pushes); "
              f"sim <-> trivial controller: {lockstep['sim_controller_frames_per_s']:.0f} "
              f"frames/s; missing from the bag: {missing_text(whole['recorded'])}; "
              "CPU per frame: " + ", ".join(f"{name} {us:.0f} us" for name, us in
                                            whole["cpu_us_per_frame"].items()), flush=True)
        if loaded is not None:
            print(f"whole graph with {loaded['busy_loops']} busy loops beside it (load average "
                  f"{loaded['load_average']:.1f}): {loaded['rates'][0]:.0f} frames/s over "
                  f"{lockstep['loaded']['driven_frames']} frames; missing from the bag: "
                  f"{missing_text(loaded['recorded'])}", flush=True)
        if not args.skip_demo:
            results["demo"] = bench_job(
                "demo", [str(ROOT / "scripts" / "demo.sh")],
                ["--simulate", "learning_curve", "--folds", "1", "--train-runs", "5",
                 "--n", "5"], args.demo_repeats, workdir)
            print(f"demo.sh: {results['demo']['graph_s']:.1f} s; in-process harness, same "
                  f"protocol: {results['demo']['inprocess_s']:.1f} s", flush=True)
        if args.full:
            results["reproduce"] = bench_job(
                "reproduce", [str(ROOT / "scripts" / "reproduce.sh")],
                ["--simulate", FULL_PROTOCOL, "--folds", "20", "--repetitions", "5",
                 "--jitter-repetitions", "5"], 1, workdir, args.reproduce_limit)
            job = results["reproduce"]
            print(f"reproduce.sh: {job['graph_s']:.1f} s; in-process harness, same protocol: "
                  f"{job['inprocess_s']:.1f} s" if job["finished"] else
                  f"reproduce.sh: stopped unfinished after {job['stopped_after_s']:.0f} s",
                  flush=True)
    results["load_average_end"] = os.getloadavg()[0]
    if args.out:
        Path(args.out).write_text(json.dumps(results, indent=2) + "\n")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
