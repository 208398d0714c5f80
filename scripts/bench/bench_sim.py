#!/usr/bin/env python3
"""Throughput of pushlearn_sim: control frames per second (medians of several repetitions).

1. physics core: World.step + World.snapshot on a scenario, against bare PyBullet stepping of
   the same bodies (resetBaseVelocity + steps_per_frame x stepSimulation, no snapshot);
2. lock-step loop through DDS: sim_node in one process, a trivial controller (answers every
   world_state with an ActuatorCommand for its frame) in another, against the raw DDS
   round-trip of the same messages with no physics (this process publishes a WorldState of
   the same size on each answer).

Usage (after scripts/setup.sh; source scripts/env.sh):
    python scripts/bench/bench_sim.py [--frames 2000] [--repeats 5] [--scenario thesis]
                                      [--out FILE.json]
"""

from __future__ import annotations

import argparse
import fcntl
import json
import os
import statistics
import struct
import subprocess
import sys
import time
from pathlib import Path

from pushlearn_cli.ament_index import executable_path

DOMAIN_LOCKS = Path("/tmp/pushlearn-test-domains")
BENCH_DOMAINS = range(120, 200)


# ---------------------------------------------------------------- physics core
def bench_core(scenario_name: str, frames: int, repeats: int) -> dict:
    import pybullet
    from pushlearn_sim.physics import World, load_scenario

    scenario = load_scenario(scenario_name)

    def push_velocity(k):
        return (0.0, 0.5 if (k // 150) % 2 == 0 else -0.5)

    def core_rate():
        with World(scenario) as world:
            start = time.perf_counter()
            for k in range(frames):
                world.step(*push_velocity(k))
                world.snapshot()
            return frames / (time.perf_counter() - start)

    def bare_rate():
        with World(scenario) as world:
            client, actuator = world.client_id, world.body_id("actuator")
            start = time.perf_counter()
            for k in range(frames):
                pybullet.resetBaseVelocity(actuator, (*push_velocity(k), 0.0), (0.0, 0.0, 0.0),
                                           physicsClientId=client)
                for _ in range(world.steps_per_frame):
                    pybullet.stepSimulation(physicsClientId=client)
            return frames / (time.perf_counter() - start)

    core = [core_rate() for _ in range(repeats)]
    bare = [bare_rate() for _ in range(repeats)]
    return {"scenario": scenario_name, "frames": frames, "repeats": repeats,
            "core_frames_per_s": statistics.median(core),
            "bare_pybullet_frames_per_s": statistics.median(bare),
            "core_runs": core, "bare_runs": bare}


# ---------------------------------------------------------------- DDS helpers
def _qos():
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                      reliability=ReliabilityPolicy.RELIABLE)


def _frame_offset() -> int:
    """Offset of WorldState.frame in the serialized message (after stamp and frame_id)."""
    from pushlearn_common.cdr import WorldStateEncoder

    return WorldStateEncoder(()).frame_offset


def run_controller(frames: int, repeats: int) -> int:
    """Trivial controller: answer each world_state; print per-window rates as JSON."""
    import rclpy
    import rclpy.executors
    from rclpy.node import Node

    from pushlearn_msgs.msg import ActuatorCommand, WorldState

    rclpy.init()
    node = Node("bench_controller")
    publisher = node.create_publisher(ActuatorCommand, "actuator_command", _qos())
    command = ActuatorCommand(cmd=ActuatorCommand.MOVE)
    marks, cpu_marks = [], []
    frame_at = _frame_offset()

    def on_state(data):
        (frame,) = struct.unpack_from("<Q", data, frame_at)
        command.frame = frame
        command.direction.y = 0.5 if (frame // 150) % 2 == 0 else -0.5
        publisher.publish(command)
        marks.append(time.perf_counter())
        if (len(marks) - 1) % frames == 0:
            cpu_marks.append(time.process_time())

    node.create_subscription(WorldState, "world_state", on_state, _qos(), raw=True)
    needed = frames * repeats + 1
    deadline = time.monotonic() + 120.0
    executor = rclpy.executors.SingleThreadedExecutor()
    executor.add_node(node)
    while len(marks) < needed and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.5)
    rates = [frames / (marks[(i + 1) * frames] - marks[i * frames])
             for i in range(repeats) if len(marks) > (i + 1) * frames]
    cpu = [(b - a) / frames for a, b in zip(cpu_marks, cpu_marks[1:], strict=False)]
    print(json.dumps({"rates": rates, "cpu_s_per_frame": cpu, "received": len(marks)}),
          flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0 if len(rates) == repeats else 1


def _start_controller(frames: int, repeats: int, env: dict) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, __file__, "--controller", "--frames", str(frames),
                             "--repeats", str(repeats)], env=env, stdout=subprocess.PIPE,
                            text=True)


def _controller_result(proc: subprocess.Popen) -> dict:
    """The controller's JSON: rates (frames/s), cpu_s_per_frame, received."""
    out, _ = proc.communicate(timeout=180)
    result = json.loads(out.strip().splitlines()[-1])
    if not result["rates"]:
        raise RuntimeError(f"controller got only {result['received']} frames")
    return result


def _process_cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process (all its threads), from /proc."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def bench_lockstep(scenario_name: str, frames: int, repeats: int, env: dict) -> dict:
    """Controller result plus the sim process's CPU time per frame answered."""
    sim = subprocess.Popen(
        [executable_path("pushlearn_sim", "sim_node"), "--ros-args", "-p",
         f"scenario:={scenario_name}", "-p", "command_timeout:=0.0", "--log-level", "warn"],
        env=env, start_new_session=True)
    try:
        time.sleep(2.0)  # the node is up and idle
        cpu_before = _process_cpu_seconds(sim.pid)
        result = _controller_result(_start_controller(frames, repeats, env))
        result["sim_cpu_s_per_frame"] = (_process_cpu_seconds(sim.pid) - cpu_before) / result[
            "received"]
    finally:
        sim.send_signal(2)
        try:
            sim.wait(timeout=10)
        except subprocess.TimeoutExpired:
            sim.kill()
            sim.wait()
    return result


def bench_raw_dds(scenario_name: str, frames: int, repeats: int, env: dict) -> dict:
    """Round trips of the serialized WorldState of a push frame, answered by the same
    controller; this process publishes frame k + 1 on the answer to frame k."""
    import rclpy
    from pushlearn_common.cdr import WorldStateEncoder
    from pushlearn_sim.physics import World, load_scenario
    from rclpy.node import Node

    from pushlearn_msgs.msg import ActuatorCommand, WorldState

    with World(load_scenario(scenario_name)) as world:
        for _ in range(40):  # the actuator touches the block: one contact, as in a push
            world.step(0.0, 0.5)
        encoder = WorldStateEncoder(world.objects)
        state = bytearray(encoder.encode(world.snapshot()))
    os.environ["ROS_DOMAIN_ID"] = env["ROS_DOMAIN_ID"]
    rclpy.init()
    node = Node("bench_pinger")
    publisher = node.create_publisher(WorldState, "world_state", _qos())
    sent = [0]

    def publish(frame):
        struct.pack_into("<Q", state, encoder.frame_offset, frame)
        publisher.publish(bytes(state))
        sent[0] = frame

    def on_command(msg):
        if msg.frame == sent[0]:
            publish(sent[0] + 1)

    node.create_subscription(ActuatorCommand, "actuator_command", on_command, _qos())
    controller = _start_controller(frames, repeats, env)
    while controller.poll() is None:
        if sent[0] == 0 and publisher.get_subscription_count():
            publish(0)  # until the controller answers the first frame
        rclpy.spin_once(node, timeout_sec=0.2)
    result = _controller_result(controller)
    node.destroy_node()
    rclpy.try_shutdown()
    return result


def _lock_domain():
    DOMAIN_LOCKS.mkdir(exist_ok=True)
    for domain in BENCH_DOMAINS:
        handle = open(DOMAIN_LOCKS / f"{domain}.lock", "w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return domain, handle
        except BlockingIOError:
            handle.close()
    raise RuntimeError(f"no free ROS_DOMAIN_ID in {BENCH_DOMAINS}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frames", type=int, default=2000, help="frames per repetition")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scenario", default="thesis")
    parser.add_argument("--out", type=Path, help="also write the figures to this JSON file")
    parser.add_argument("--controller", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.frames < 1 or args.repeats < 1:
        parser.error("--frames and --repeats must be >= 1")
    if args.controller:
        return run_controller(args.frames, args.repeats)

    results = {"core": bench_core(args.scenario, args.frames, args.repeats)}
    core = results["core"]
    print(f"physics core ({args.scenario}): {core['core_frames_per_s']:.0f} frames/s "
          f"(bare PyBullet stepping: {core['bare_pybullet_frames_per_s']:.0f} frames/s)",
          flush=True)
    domain, lock = _lock_domain()
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    lockstep = bench_lockstep(args.scenario, args.frames, args.repeats, env)
    raw = bench_raw_dds(args.scenario, args.frames, args.repeats, env)
    lock.close()
    results["dds"] = {
        "frames": args.frames, "repeats": args.repeats,
        "lockstep_frames_per_s": statistics.median(lockstep["rates"]),
        "raw_round_trips_per_s": statistics.median(raw["rates"]),
        "sim_cpu_us_per_frame": 1e6 * lockstep["sim_cpu_s_per_frame"],
        "controller_cpu_us_per_frame": 1e6 * statistics.median(lockstep["cpu_s_per_frame"]),
        "lockstep_runs": lockstep["rates"], "raw_runs": raw["rates"]}
    results["load_average_1min"] = os.getloadavg()[0]
    dds = results["dds"]
    print(f"lock-step through DDS: {dds['lockstep_frames_per_s']:.0f} frames/s "
          f"(raw DDS round trips of the same messages: {dds['raw_round_trips_per_s']:.0f}/s); "
          f"CPU per frame: sim_node {dds['sim_cpu_us_per_frame']:.0f} us, controller "
          f"{dds['controller_cpu_us_per_frame']:.0f} us; load average "
          f"{results['load_average_1min']:.1f} on {os.cpu_count()} CPUs")
    if args.out:
        args.out.write_text(json.dumps(results, indent=2) + "\n")
        print(f"written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
