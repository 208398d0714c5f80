"""Load (issue 6, "Load"). The figures are printed (run with ``-s``), not asserted: wall-clock
rates depend on the host; what is asserted is that nothing is lost, nothing crashes and the
overload is reported.

- 50 objects at 100 Hz in realtime mode with the gating model learning online and a frame
  budget below its cost: simulator rate, model frames / learned / overruns (reported), and
  the core's per-frame learn + predict cost.
- The recorder gets world states at 1 kHz: every published message is in the bag (5 s by
  default, 60 s under the ``soak`` marker).
- Soak (``soak`` marker): 10 minutes of realtime simulation with the model learning and
  being overloaded (budget below its cost); memory of both processes at start and end.
"""

import math
import statistics
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import yaml
from conftest import installed_executable
from pushlearn_bag.reader import read_messages
from pushlearn_models.conversions import world_from_msg
from pushlearn_models.core.registry import create_model
from pushlearn_models.core.state import Action
from pushlearn_models.evaluation.inprocess import world_state
from pushlearn_sim.physics import World, parse_scenario
from std_srvs.srv import Trigger

pytest_plugins = ("node_fixtures",)

OBJECTS = 50
RATE_HZ = 100.0


def grid_scenario(path: Path, objects: int = OBJECTS) -> Path:
    """The actuator and ``objects - 1`` 0.1 m cubes on a 0.3 m grid ahead of it."""
    side = math.ceil(math.sqrt(objects - 1))
    specs = [{"name": "actuator", "id": 0, "shape": "sphere", "size": [0.025], "mass": 10.0,
              "friction": 0.01, "start": {"x": 0.0, "y": 0.0}}]
    for i in range(objects - 1):
        row, column = divmod(i, side)
        specs.append({"name": f"cube_{i + 1:02d}", "id": i + 1, "shape": "box",
                      "size": [0.1, 0.1, 0.1], "mass": 1.0, "friction": 0.9,
                      "spinning_friction": 0.045,
                      "start": {"x": 0.3 * (column - (side - 1) / 2), "y": 0.25 + 0.3 * row}})
    path.write_text(yaml.safe_dump({"name": "grid", "objects": specs}))
    return path


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise AssertionError(f"no VmRSS for {pid}")


def node_pid(process) -> int:
    """The node's own pid (the process itself; ros2 run is not in between here)."""
    return process.proc.pid


def test_core_per_frame_cost_of_the_gating_model_with_50_objects(tmp_path):
    scenario = parse_scenario(yaml.safe_load(grid_scenario(tmp_path / "grid.yaml")
                                             .read_text()), "grid.yaml")
    world = World(scenario)
    model = create_model("gating")
    push = Action(0.0, 0.5)
    costs = []
    try:
        previous = world_state(world)
        assert len(previous.objects) == OBJECTS
        for _ in range(300):
            world.step(*push.vector)
            current = world_state(world)
            started = time.perf_counter()
            model.learn(previous, push, current)
            predicted = model.predict(current, push)
            costs.append(time.perf_counter() - started)
            previous = current
    finally:
        world.close()
    assert len(predicted.objects) == OBJECTS
    assert sum(model.node_counts().values()) > 0
    costs.sort()
    print(f"gating model, {OBJECTS} objects: learn + predict per frame median "
          f"{statistics.median(costs) * 1e3:.2f} ms, p99 {costs[int(0.99 * len(costs))] * 1e3:.2f}"
          f" ms over {len(costs)} frames")


class StreamCounter:
    """Counts the world states the client receives and the frames the simulator stepped
    (frame differences within a run), dropping the messages it has counted so a long soak
    does not hold them all; notes the longest gap between two model_status messages."""

    def __init__(self, client):
        self.client = client
        del client.worlds[:-1]  # counting starts at the newest world state
        self.last = client.worlds[-1]
        self.received = self.stepped = 0
        self.status_count, self.status_at, self.status_gap = len(client.status), \
            time.monotonic(), 0.0

    def update(self):
        worlds = self.client.worlds
        count = len(worlds)
        for world in worlds[:count]:
            if world is self.last:
                continue
            self.received += 1
            self.stepped += (world.frame - self.last.frame if world.run == self.last.run
                             else world.frame)
            self.last = world
        del worlds[:count - 1]
        now = time.monotonic()
        if len(self.client.status) != self.status_count:
            self.status_count, self.status_at = len(self.client.status), now
        self.status_gap = max(self.status_gap, now - self.status_at)


def run_realtime_graph(client, start_process, start_model, tmp_path, seconds, model_params=(),
                       push_frames=300, report_every=0.0):
    """Simulator (realtime, 100 Hz, 50 objects) and gating model; the model drives scripted
    pushes of ``push_frames`` frames, the world is reset between them. Returns the figures."""
    scenario = grid_scenario(tmp_path / "grid.yaml")
    sim = start_process([installed_executable("pushlearn_sim", "sim_node"), "--ros-args",
                         "-p", f"scenario:={scenario}", "-p", "mode:=realtime",
                         "-p", "marker_rate:=1.0"], name="sim")
    assert sim.wait_for_output("scenario", 30), sim.output()
    model = start_model("model:=gating", "marker_rate:=1.0", *model_params)
    client.wait_model_ready()
    memory_start = (rss_mb(node_pid(sim)), rss_mb(node_pid(model)))
    first_status = client.fresh_status()
    # the model has seen a frame; this client may not have yet (under load it lags)
    client.wait(lambda: client.worlds, 30, "a world state at the test client")
    counter = StreamCounter(client)
    started = last_report = time.monotonic()
    runs = 0
    while time.monotonic() - started < seconds:
        answer = client.start_run(push_frames)
        assert answer.success, answer.message
        runs += 1
        end = min(started + seconds, time.monotonic() + push_frames / RATE_HZ)
        while time.monotonic() < end:
            assert sim.proc.poll() is None and model.proc.poll() is None
            time.sleep(0.2)
            counter.update()
            if report_every and time.monotonic() - last_report >= report_every:
                last_report = time.monotonic()
                print(f"  t={last_report - started:.0f} s: sim {counter.stepped} frames, "
                      f"model status {client.status[-1]['frames']} frames / "
                      f"{client.status[-1]['overruns']} overruns, longest status gap "
                      f"{counter.status_gap:.1f} s, RSS sim {rss_mb(node_pid(sim)):.1f} MB, "
                      f"model {rss_mb(node_pid(model)):.1f} MB", flush=True)
        if time.monotonic() - started < seconds:
            assert client.call("reset", Trigger.Request()).success
    elapsed = time.monotonic() - started
    counter.update()
    received, stepped = counter.received, counter.stepped
    status = client.fresh_status()
    memory_end = (rss_mb(node_pid(sim)), rss_mb(node_pid(model)))
    assert sim.proc.poll() is None and model.proc.poll() is None
    assert len(client.worlds[-1].models) == OBJECTS
    assert all(all(math.isfinite(m.pose.position.x) for m in w.models)
               for w in client.worlds[-50:])
    assert world_from_msg(client.worlds[-1])  # a valid world after the load
    figures = {
        "seconds": elapsed, "runs": runs,
        "sim_frames_per_s": stepped / elapsed,
        "world_states_received_per_s": received / elapsed,
        "model_frames_per_s": (status["frames"] - first_status["frames"]) / elapsed,
        "learned": status["learned"], "overruns": status["overruns"],
        "rejected": status["rejected"], "frames": status["frames"],
        "longest_status_gap_s": counter.status_gap,
        "sim_rss_mb": memory_start[0], "sim_rss_end_mb": memory_end[0],
        "model_rss_mb": memory_start[1], "model_rss_end_mb": memory_end[1],
        "node_counts": sum(status["node_counts"].values()),
    }
    print("realtime graph, 50 objects:", ", ".join(
        f"{k} {v:.1f}" if isinstance(v, float) else f"{k} {v}" for k, v in figures.items()))
    return figures, model


def test_50_objects_at_100_hz_realtime_with_an_overloaded_gating_model(
        client, start_process, start_model, tmp_path):
    """The gating model learns online from 50 objects; its budget (0.5 ms) is below its
    per-frame cost, so every such frame is an overrun, counted in model_status and warned
    about at most every 2 s, while the simulator keeps running."""
    figures, model = run_realtime_graph(client, start_process, start_model, tmp_path, 8.0,
                                        model_params=("frame_budget:=0.0005",))
    assert figures["learned"] > 0 and figures["node_counts"] > 0
    assert figures["overruns"] > 0
    # the log's stamps: "[WARN] [<seconds>] [model]: frame F took ... > budget 0.5 ms ..."
    stamps = [float(line.split("] [", 2)[1]) for line in model.output().splitlines()
              if "> budget 0.5 ms" in line]
    assert stamps, model.output()
    gaps = [b - a for a, b in zip(stamps, stamps[1:], strict=False)]
    assert all(gap >= 1.9 for gap in gaps), (gaps, model.output())  # at most every 2 s
    assert "Traceback" not in model.output()


@pytest.mark.soak
def test_soak_10_minutes_overloaded_realtime_graph_memory(client, start_process, start_model,
                                                          tmp_path):
    figures, model = run_realtime_graph(client, start_process, start_model, tmp_path, 600.0,
                                        model_params=("frame_budget:=0.0005",),
                                        report_every=60.0)
    assert figures["overruns"] > 0 and figures["learned"] > 0
    assert "Traceback" not in model.output()


PUBLISHER = textwrap.dedent("""
    import sys, time, rclpy
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from pushlearn_msgs.msg import ModelState, WorldState
    rate, seconds = float(sys.argv[1]), float(sys.argv[2])
    rclpy.init()
    node = rclpy.create_node("kilohertz_publisher")
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                     reliability=ReliabilityPolicy.RELIABLE)
    pub = node.create_publisher(WorldState, "world_state", qos)
    while pub.get_subscription_count() == 0:
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(1.0)  # the recorder's subscription has matched our writer too
    msg = WorldState()
    msg.models = [ModelState(name=f"object_{i}", id=i) for i in range(3)]
    count, started = 0, time.monotonic()
    period = 1.0 / rate
    while count < rate * seconds:
        msg.frame = count
        pub.publish(msg)
        count += 1
        delay = started + count * period - time.monotonic()
        if delay > 0:
            time.sleep(delay)
    elapsed = time.monotonic() - started
    pub.wait_for_all_acked(rclpy.duration.Duration(seconds=30))
    print(f"published {count} in {elapsed:.2f} s", flush=True)
    rclpy.shutdown()
""")


def record_at_one_khz(start_process, tmp_path, seconds):
    bag = tmp_path / "bag"
    recorder = start_process([installed_executable("pushlearn_bag", "recorder"),
                              "/world_state", "-o", str(bag)], name="recorder")
    assert recorder.wait_for_output("Recording to", 30), recorder.output()
    publisher = subprocess.run([sys.executable, "-c", PUBLISHER, "1000", str(seconds)],
                               capture_output=True, text=True, timeout=seconds + 120)
    assert publisher.returncode == 0, publisher.stderr
    published = int(publisher.stdout.split()[1])
    assert recorder.stop() == 0, recorder.output()
    frames = [m.message.frame for m in read_messages(bag)]
    print(f"1 kHz to the recorder: {publisher.stdout.strip()}, {len(frames)} in the bag")
    assert len(frames) == published == int(1000 * seconds)
    assert sorted(frames) == list(range(published))


def test_recorder_keeps_every_world_state_at_1_khz_for_5_s(start_process, tmp_path):
    record_at_one_khz(start_process, tmp_path, 5.0)


@pytest.mark.soak
def test_recorder_keeps_every_world_state_at_1_khz_for_60_s(start_process, tmp_path):
    record_at_one_khz(start_process, tmp_path, 60.0)
