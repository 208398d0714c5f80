"""What both experiment runners share: driving the simulator and a model node through their
services, watching ``world_state`` / ``prediction``, and announcing every run on
``run_info`` (std_msgs/String: the run's ``RunSpec`` JSON plus the simulator's run id) so that
a bag of the experiment can be evaluated offline (thesis §5.2, §5.3).

A runner's experiment logic runs in the main thread and blocks on service answers and on
world states. Service answers and ``model_status`` come through a C++ EventsExecutor spun in
a background thread; world states and predictions are not delivered to any callback: the
runner takes the newest one from its subscription when it looks (it needs a few per run of
the ~1,000 a second the lock-step loop publishes).
"""

from __future__ import annotations

import json
import signal
import threading
import time
from pathlib import Path

import rclpy
from pushlearn_common.cdr import frame_and_run
from pushlearn_common.executor_loop import init_or_report, spin_until
from pushlearn_common.starter_watch import stop_with_starter
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from std_msgs.msg import String
from std_srvs.srv import Trigger

from pushlearn_models.conversions import world_from_serialized, yaw_to_quaternion
from pushlearn_models.core.state import ACTUATOR_NAME, CMD_MOVE, CMD_NOTHING
from pushlearn_models.parameters import POSITIVE, declare
from pushlearn_msgs.msg import WorldState
from pushlearn_msgs.srv import SetPose, StartRun

# Only the newest message is ever looked at; reliable, so that the last frame of a run (after
# which the lock-step loop waits) is never lost.
NEWEST_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                        reliability=ReliabilityPolicy.RELIABLE)
INFO_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
POLL_PERIOD = 0.002  # s between looks at the newest world state while waiting
POSE_TOLERANCE = 1e-6  # m / rad: a pose within this counts as already in place


class RunnerError(RuntimeError):
    """The experiment cannot go on (a node is missing, silent or refuses); the text says
    which and why."""


class WorldSample:
    """One serialized world state (or prediction): run and frame read from its head, the core
    world state decoded on first use."""

    __slots__ = ("data", "frame", "run", "_world")

    def __init__(self, data: bytes):
        self.data = data
        self.frame, self.run = frame_and_run(data)
        self._world = None

    @property
    def world(self):
        if self._world is None:
            self._world = world_from_serialized(self.data)
        return self._world


class NewestWorldState:
    """The newest WorldState message of one topic, taken from a subscription of ``node`` when
    asked for. ``node`` is spun by no executor, so no message reaches a callback: the DDS
    reader keeps the newest sample and the rest never leave the middleware."""

    def __init__(self, node: Node, topic: str):
        self._subscription = node.create_subscription(WorldState, topic, lambda _: None,
                                                      NEWEST_QOS, raw=True)
        self.sample: WorldSample | None = None

    def newest(self) -> WorldSample | None:
        """The newest sample received so far, or None."""
        handle = self._subscription.handle
        with handle:
            taken = handle.take_message(WorldState, True)
        if taken is not None:
            self.sample = WorldSample(taken[0])
        return self.sample


def resolve_name(name: str, names) -> str:
    """``name`` itself when the world holds an object of that name, else a RunnerError
    naming the objects it does hold."""
    if name in names:
        return name
    raise RunnerError(f"object '{name}' is not in the world (objects: {', '.join(names)})")


class RunnerNode(Node):
    """Clients of the simulator (``reset``, ``set_pose``) and of the model node
    (``start_run``, ``reset_model``), the ``run_info`` publisher and the latest world state
    and prediction, each waited for with a timeout."""

    def __init__(self, name: str):
        super().__init__(name)
        self.timeout = declare(self, "timeout", 10.0, require=POSITIVE)
        self.out_dir = Path(declare(self, "out", "out/run"))
        self.model_ns = declare(self, "model_namespace", "").rstrip("/")
        prefix = f"{self.model_ns}/" if self.model_ns else ""
        self.reset_client = self.create_client(Trigger, "reset")
        self.pose_client = self.create_client(SetPose, "set_pose")
        self.run_client = self.create_client(StartRun, prefix + "start_run")
        self.model_reset_client = self.create_client(Trigger, prefix + "reset_model")
        self.info_pub = self.create_publisher(String, "run_info", INFO_QOS)
        self.create_subscription(String, prefix + "model_status", self._on_status, 10)
        # World states and predictions come at the lock-step rate: taken when looked at, from
        # a node that no executor spins.
        self.stream_node = Node(f"{name}_streams", namespace=self.get_namespace(),
                                enable_rosout=False, start_parameter_services=False)
        self.worlds = NewestWorldState(self.stream_node, "world_state")
        self.predictions = NewestWorldState(self.stream_node, prefix + "prediction")
        self.status = {}
        self.frames_driven = 0
        self.driving_time = 0.0

    def destroy_node(self):
        self.stream_node.destroy_node()
        return super().destroy_node()

    # ------------------------------------------------------------------ receiving
    def _on_status(self, msg):
        try:
            self.status = json.loads(msg.data)
        except json.JSONDecodeError:
            pass

    def wait_until(self, predicate, what: str, timeout: float | None = None):
        """Poll ``predicate()`` every POLL_PERIOD s until it is true; RunnerError naming
        ``what`` on timeout."""
        timeout = self.timeout if timeout is None else timeout
        deadline = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > deadline:
                raise RunnerError(f"timed out after {timeout:g} s waiting for {what}")
            time.sleep(POLL_PERIOD)

    def wait_sample(self, stream: NewestWorldState, predicate, what: str,
                    timeout: float | None = None) -> WorldSample:
        """The first newest sample of ``stream`` for which ``predicate(sample)`` holds."""
        found = []

        def check():
            sample = stream.newest()
            if sample is not None and predicate(sample):
                found.append(sample)
                return True
            return False

        self.wait_until(check, what, timeout)
        return found[0]

    def wait_world(self, predicate, what: str, timeout: float | None = None) -> WorldSample:
        """The first newest world state for which ``predicate(sample)`` holds."""
        return self.wait_sample(self.worlds, predicate, what, timeout)

    # ------------------------------------------------------------------ calling
    def request(self, client, request, what: str, timeout: float | None = None):
        """The answer of ``client``'s service to ``request`` within ``timeout`` s (default:
        parameter ``timeout``); RunnerError naming ``what`` when there is none."""
        timeout = self.timeout if timeout is None else timeout
        if not client.wait_for_service(timeout_sec=self.timeout):
            raise RunnerError(f"service {client.srv_name} not available after "
                              f"{self.timeout:g} s ({what})")
        future = client.call_async(request)
        done = threading.Event()
        future.add_done_callback(lambda _: done.set())
        if not done.wait(timeout):
            raise RunnerError(f"service {client.srv_name} did not answer within "
                              f"{timeout:g} s ({what})")
        return future.result()

    def call(self, client, request, what: str):
        """``request`` for a service answering with ``success`` and ``message``; RunnerError
        when it refuses."""
        response = self.request(client, request, what)
        if not response.success:
            raise RunnerError(f"{client.srv_name} refused ({what}): {response.message}")
        return response

    def wait_for_graph(self):
        """Wait (bounded) for the simulator's first world state and the model's services,
        so a runner started before them does not fail."""
        self.wait_world(lambda m: True, "the simulator's world_state", 3 * self.timeout)
        for client in (self.reset_client, self.pose_client, self.run_client,
                       self.model_reset_client):
            if not client.wait_for_service(timeout_sec=3 * self.timeout):
                raise RunnerError(f"service {client.srv_name} not available")

    def reset_model(self):
        self.call(self.model_reset_client, Trigger.Request(), "fresh model")

    def start_run(self, mode: int, velocity, frames: int, start):
        """A scripted run on the model node from the world state ``start`` on."""
        request = StartRun.Request(mode=int(mode), frames=int(frames), run=int(start.run),
                                   frame=int(start.frame))
        request.cmd = CMD_MOVE if any(velocity) else CMD_NOTHING
        request.direction.x, request.direction.y = (float(v) for v in velocity)
        self.call(self.run_client, request, f"start a run of {frames} frames")

    # ------------------------------------------------------------------ runs
    def prepare_run(self, spec):
        """Reset the world, place the actuator and the objects as ``spec`` says, publish the
        run on ``run_info`` and return the run's first world state (core)."""
        newest = self.worlds.newest()
        previous = newest.run if newest is not None else None
        self.call(self.reset_client, Trigger.Request(), "reset")
        # Any frame of the new run, not only frame 0: only the newest world state is kept,
        # and when the reset's answer reaches a loaded runner later than the simulator's
        # command_timeout, the idle world has already stepped on (zero velocity) and frame 0
        # is never the newest again.
        first = self.wait_world(lambda m: m.run != previous, "the first frame after reset")
        world = first.world
        poses = {ACTUATOR_NAME: (spec.start[0], spec.start[1], 0.0)}
        for name, pose in spec.objects.items():
            poses[resolve_name(name, world.names)] = tuple(pose)
        placed = []
        for name, (x, y, yaw) in poses.items():
            obj = world.get(name)
            if (abs(obj.x - x) > POSE_TOLERANCE or abs(obj.y - y) > POSE_TOLERANCE
                    or abs(obj.yaw - yaw) > POSE_TOLERANCE):
                self.set_pose(name, x, y, yaw)
                placed.append((name, x, y))
        if placed:
            world = self.await_placement(first, placed)
        self.info_pub.publish(String(data=spec.to_json(run=world.run)))
        return world

    def set_pose(self, name, x, y, yaw):
        request = SetPose.Request(name=name)
        request.pose.position.x, request.pose.position.y = float(x), float(y)
        (request.pose.orientation.x, request.pose.orientation.y,
         request.pose.orientation.z, request.pose.orientation.w) = yaw_to_quaternion(yaw)
        self.call(self.pose_client, request, f"place {name}")

    def await_placement(self, before, placed):
        """The world state that shows the placed objects: in lock-step the simulator
        republishes the frame it waits for after every ``set_pose``. That may be a later frame
        than ``before`` when the simulator's ``command_timeout`` stepped the idle world while
        the objects were being placed (a loaded machine)."""

        def shows_placement(m):
            if m.run != before.run or m.frame < before.frame:
                return False
            return all(abs(m.world.get(n).x - x) < 1e-3 and abs(m.world.get(n).y - y) < 1e-3
                       for n, x, y in placed)

        return self.wait_world(shows_placement, "the placed objects").world

    def wait_model_at(self, world):
        """Wait until the model node reports that it has seen ``world``'s run and frame."""
        self.status = {}
        self.wait_until(lambda: self.status.get("run") == world.run
                        and self.status.get("frame") == world.frame,
                        f"the model node at frame {world.frame} of run {world.run}")

    def wait_frame(self, run: int, frame: int):
        """The world state of ``frame`` in ``run`` (core)."""
        return self.wait_world(lambda m: m.run == run and m.frame >= frame,
                               f"frame {frame} of run {run}").world

    def wait_prediction(self, run: int, frame: int):
        """The model's prediction of ``frame`` in ``run`` (core)."""
        return self.wait_sample(self.predictions, lambda m: m.run == run and m.frame >= frame,
                                f"the prediction of frame {frame} of run {run}").world

    def count_frames(self, frames: int, seconds: float):
        """Account ``frames`` lock-step frames driven in ``seconds`` of wall time."""
        self.frames_driven += int(frames)
        self.driving_time += seconds

    def frame_rates(self, elapsed: float) -> dict:
        """Frames driven, wall time, frames/s overall and within runs (the lock-step loop
        alone, without the resets and placements between runs)."""
        return {"frames": self.frames_driven, "wall_time_s": elapsed,
                "frames_per_s": self.frames_driven / elapsed if elapsed > 0 else 0.0,
                "lockstep_frames_per_s": (self.frames_driven / self.driving_time
                                          if self.driving_time > 0 else 0.0)}

    def write_results(self, results: dict) -> Path:
        self.out_dir.mkdir(parents=True, exist_ok=True)
        path = self.out_dir / "results.json"
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(results, indent=2, sort_keys=True) + "\n")
        tmp.replace(path)
        return path


def interrupt_on_signals():
    """SIGINT and SIGTERM raise KeyboardInterrupt in the main thread, once: the experiment
    stops where it waits, and the clean-up after it is not cut short by a second signal. The
    context stays up until the executor thread has ended (the EventsExecutor logs a callback
    that hits a shut-down context as a fatal exception). The end of the script that started
    the runner (``starter_watch``) sends SIGTERM too."""

    def interrupt(signum, frame):
        for each in (signal.SIGINT, signal.SIGTERM):
            signal.signal(each, signal.SIG_IGN)
        raise KeyboardInterrupt

    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, interrupt)
    stop_with_starter("runner")


def run_experiment(node_factory, experiment) -> int:
    """Spin ``node_factory()`` in a background thread, run ``experiment(node)`` in this one;
    exit status 0 on success, 1 on a RunnerError, 130 on SIGINT (Ctrl-C) or SIGTERM."""
    if not init_or_report("runner"):
        return 1
    node = thread = None
    stop = Future()
    status = 0
    try:
        interrupt_on_signals()
        try:
            node = node_factory()
        except ValueError as err:
            rclpy.logging.get_logger("runner").fatal(f"cannot start: {err}")
            return 1
        executor = EventsExecutor()
        executor.add_node(node)
        thread = threading.Thread(target=spin_until, args=(executor, stop), daemon=True)
        thread.start()
        try:
            experiment(node)
        except RunnerError as err:
            node.get_logger().error(str(err))
            status = 1
    except KeyboardInterrupt:
        status = 130
    finally:
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, signal.SIG_IGN)
        # The executor thread ends before the node and the context go away under it.
        stop.set_result(True)
        if thread is not None:
            thread.join()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status
