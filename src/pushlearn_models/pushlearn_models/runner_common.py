"""What both experiment runners share: driving the simulator and a model node through their
services, watching ``world_state`` / ``prediction``, and announcing every run on
``run_info`` (std_msgs/String: the run's ``RunSpec`` JSON plus the simulator's run id) so that
a bag of the experiment can be evaluated offline (thesis §5.2, §5.3).

A runner's experiment logic runs in the main thread and blocks on service answers and on
world states; a background executor thread receives them.
"""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import rclpy
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from std_msgs.msg import String
from std_srvs.srv import Trigger

from pushlearn_models.conversions import world_from_msg, yaw_to_quaternion
from pushlearn_models.core.state import ACTUATOR_NAME, CMD_MOVE, CMD_NOTHING
from pushlearn_models.parameters import POSITIVE, declare
from pushlearn_msgs.msg import WorldState
from pushlearn_msgs.srv import SetPose, StartRun

STREAM_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                        reliability=ReliabilityPolicy.RELIABLE)
INFO_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
POLL_PERIOD = 0.002  # s between looks at the newest world state while waiting
POSE_TOLERANCE = 1e-6  # m / rad: a pose within this counts as already in place


class RunnerError(RuntimeError):
    """The experiment cannot go on (a node is missing, silent or refuses); the text says
    which and why."""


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
        # World states and predictions arrive at the lock-step rate; they are kept raw and
        # deserialised only when a waiting runner looks at the newest one.
        self.create_subscription(WorldState, "world_state", self._on_world, STREAM_QOS,
                                 raw=True)
        self.create_subscription(WorldState, prefix + "prediction", self._on_prediction,
                                 STREAM_QOS, raw=True)
        self.create_subscription(String, prefix + "model_status", self._on_status, 10)
        self._lock = threading.Lock()
        self._raw = {"world": None, "prediction": None}
        self._decoded = {"world": (None, None), "prediction": (None, None)}
        self.status = {}
        self.frames_driven = 0
        self.driving_time = 0.0

    # ------------------------------------------------------------------ receiving
    def _on_world(self, data: bytes):
        self._raw["world"] = data

    def _on_prediction(self, data: bytes):
        self._raw["prediction"] = data

    def _on_status(self, msg):
        try:
            self.status = json.loads(msg.data)
        except json.JSONDecodeError:
            pass

    def _latest(self, kind: str):
        """The newest message of ``kind`` (deserialised once per message), or None."""
        data = self._raw[kind]
        if data is None:
            return None
        with self._lock:
            raw, msg = self._decoded[kind]
            if raw is not data:
                msg = deserialize_message(data, WorldState)
                self._decoded[kind] = (data, msg)
            return msg

    @property
    def world_msg(self):
        return self._latest("world")

    @property
    def prediction_msg(self):
        return self._latest("prediction")

    def wait_until(self, predicate, what: str, timeout: float | None = None):
        """Poll ``predicate()`` every POLL_PERIOD s until it is true; RunnerError naming
        ``what`` on timeout."""
        timeout = self.timeout if timeout is None else timeout
        deadline = time.monotonic() + timeout
        while not predicate():
            if not rclpy.ok():
                raise ExternalShutdownException()
            if time.monotonic() > deadline:
                raise RunnerError(f"timed out after {timeout:g} s waiting for {what}")
            time.sleep(POLL_PERIOD)

    def wait_world(self, predicate, what: str, timeout: float | None = None):
        """The first world state message seen for which ``predicate(msg)`` holds."""
        found = []

        def check():
            msg = self.world_msg
            if msg is not None and predicate(msg):
                found.append(msg)
                return True
            return False

        self.wait_until(check, what, timeout)
        return found[0]

    # ------------------------------------------------------------------ calling
    def call(self, client, request, what: str):
        if not client.wait_for_service(timeout_sec=self.timeout):
            raise RunnerError(f"service {client.srv_name} not available after "
                              f"{self.timeout:g} s ({what})")
        future = client.call_async(request)
        done = threading.Event()
        future.add_done_callback(lambda _: done.set())
        if not done.wait(self.timeout):
            raise RunnerError(f"service {client.srv_name} did not answer within "
                              f"{self.timeout:g} s ({what})")
        response = future.result()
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
        previous = self.world_msg.run if self.world_msg is not None else None
        self.call(self.reset_client, Trigger.Request(), "reset")
        # Any frame of the new run, not only frame 0: only the newest world state is kept,
        # and when the reset's answer reaches a loaded runner later than the simulator's
        # command_timeout, the idle world has already stepped on (zero velocity) and frame 0
        # is never the newest again.
        msg = self.wait_world(lambda m: m.run != previous, "the first frame after reset")
        world = world_from_msg(msg)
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
            world = self.await_placement(msg, placed)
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
            world = world_from_msg(m)
            return all(abs(world.get(n).x - x) < 1e-3 and abs(world.get(n).y - y) < 1e-3
                       for n, x, y in placed)

        return world_from_msg(self.wait_world(shows_placement, "the placed objects"))

    def wait_model_at(self, world):
        """Wait until the model node reports that it has seen ``world``'s run and frame."""
        self.status = {}
        self.wait_until(lambda: self.status.get("run") == world.run
                        and self.status.get("frame") == world.frame,
                        f"the model node at frame {world.frame} of run {world.run}")

    def wait_frame(self, run: int, frame: int):
        """The world state of ``frame`` in ``run`` (core)."""
        return world_from_msg(self.wait_world(
            lambda m: m.run == run and m.frame >= frame, f"frame {frame} of run {run}"))

    def wait_prediction(self, run: int, frame: int):
        """The model's prediction of ``frame`` in ``run`` (core)."""
        self.wait_until(lambda: self.prediction_msg is not None
                        and self.prediction_msg.run == run
                        and self.prediction_msg.frame >= frame,
                        f"the prediction of frame {frame} of run {run}")
        return world_from_msg(self.prediction_msg)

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


def run_experiment(node_factory, experiment) -> int:
    """Spin ``node_factory()`` in a background thread, run ``experiment(node)`` in this one;
    exit status 0 on success, 1 on a RunnerError, 130 on Ctrl-C."""
    rclpy.init()
    node = executor = thread = None
    status = 0
    try:
        try:
            node = node_factory()
        except ValueError as err:
            rclpy.logging.get_logger("runner").fatal(f"cannot start: {err}")
            return 1
        executor = MultiThreadedExecutor(num_threads=2)
        executor.add_node(node)
        thread = threading.Thread(target=executor.spin, daemon=True)
        thread.start()
        try:
            experiment(node)
        except RunnerError as err:
            node.get_logger().error(str(err))
            status = 1
    except (KeyboardInterrupt, ExternalShutdownException):
        status = 130
    finally:
        # Stop the executor thread before the node and the context go away under it.
        if executor is not None:
            executor.shutdown(timeout_sec=2.0)
        if thread is not None:
            thread.join(timeout=2.0)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status
