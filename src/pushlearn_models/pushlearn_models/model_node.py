"""model_node: a pushlearn model learning online in the ROS graph (thesis §3.1, Fig. 3.1, §5.1.1).

On every world state it is updated with the transition it has just observed, predicts the
next state and, when it drives the actuator, answers the state with a command. In lock-step
the simulator waits for that command, so the model is always in the loop: no frame can pass
before the model has learned from it. A transition is learned with the action the simulator
reports it applied (``core.transition``: a capped MOVE with the capped velocity; a timed-out,
GRAB / RELEASE or non-finite frame not at all), counted in ``model_status`` as ``capped``,
``other_action`` and ``not_applied``.

Topics: subscribes ``world_state`` (pushlearn_msgs/WorldState) and ``actuator_command``
(pushlearn_msgs/ActuatorCommand, the command applied for a frame — its own or another
controller's); publishes ``prediction`` (WorldState, ``frame`` = the frame predicted),
``prediction_markers`` (visualization_msgs/MarkerArray, translucent), ``actuator_command``
(while it drives) and ``model_status`` (std_msgs/String, JSON counters, 2 Hz from a thread of
its own, so that it keeps its rate while frame callbacks overrun).

Services: ``start_run`` (pushlearn_msgs/StartRun: a constant action primitive for N frames
and the learning mode, §5.2.1/§5.2.4; MOVE or NOTHING, the commands the simulator supports),
``reset_model`` (std_srvs/Trigger: a fresh model; drops the scripted run, also one still
waiting for its first frame), ``save_model`` / ``load_model`` (pushlearn_msgs/Snapshot;
absolute paths only). Action: ``move_to_target`` (pushlearn_msgs/MoveToTarget, §5.3).

Parameters: ``model`` (gating | interaction), ``preset`` (default | thesis),
``snapshot_path`` (absolute; loaded on start when it exists), ``snapshot_every_frames`` (0 = never),
``frame_budget`` (s, 0.01 = 100 Hz), ``marker_rate`` (Hz of wall time, 0 = every frame),
``marker_alpha``, ``max_jump`` / ``max_turn`` (per-frame teleport limits, m / rad),
``processing_delay`` (s slept on every accepted frame: an artificially slow model for overload
tests, 0 = none), ``silence_timeout`` (s without a world state once frames have arrived:
warn with how long the stream has been silent, abort a running goal; 0 = never; counted
in the time the node itself runs, so that a stall of its own is not the simulator's silence,
and from the start of a run or goal at the latest, since an idle lock-step world is silent).
"""

from __future__ import annotations

import json
import math
import sys
import threading
import time
from pathlib import Path

import rclpy
from pushlearn_common.executor_loop import run_node
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.task import Future
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from pushlearn_models.action_source import (
    MODES,
    LearningMode,
    ScriptedRun,
    TargetPursuit,
    validate_goal,
)
from pushlearn_models.conversions import (
    InvalidMessageError,
    WorldReader,
    WorldSerializer,
    action_from_msg,
    serialize_action,
    world_from_msg,
)
from pushlearn_models.core.config import ConfigError, preset
from pushlearn_models.core.registry import create_model, model_kinds
from pushlearn_models.core.snapshot import SnapshotError
from pushlearn_models.core.state import (
    CMD_GRAB,
    CMD_MOVE,
    CMD_NOTHING,
    CMD_RELEASE,
    Action,
    Target,
)
from pushlearn_models.core.transition import COUNTERS, learnable_action
from pushlearn_models.frame_stream import FrameStream, JumpLimits, Verdict
from pushlearn_models.markers import prediction_markers
from pushlearn_models.parameters import NON_NEGATIVE, ParameterError, declare, one_of
from pushlearn_msgs.action import MoveToTarget
from pushlearn_msgs.msg import ActuatorCommand, WorldState
from pushlearn_msgs.srv import Snapshot, StartRun

# Reliable and as deep as the simulator's world states (sim_node.STATE_QOS): with KEEP_LAST
# the writer's history is all a reader that missed samples can be repaired from, and it asks
# again only at the writer's next heartbeat (every 0.1 s with the lock-step profile, 3 s with
# Fast DDS's default). With 100 and 3 s, a recorder that fell behind under load lost every
# command and prediction overwritten meanwhile (1-4 of a reproduce.sh --hosts bag; 129 and
# 130 of a 400-frame run while it was stopped).
STREAM_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                        reliability=ReliabilityPolicy.RELIABLE)
WARN_PERIOD = 2.0  # s of wall time between repeated warnings of one kind
STATUS_PERIOD = 0.5  # s of wall time between model_status messages
STOP = Action(0.0, 0.0, CMD_NOTHING)
UNSUPPORTED_COMMANDS = {CMD_GRAB: "GRAB", CMD_RELEASE: "RELEASE"}
WATCHDOG_PERIOD = 0.05  # s of wall time between checks for cancels and lost commands
# Silence is counted in the time this process ran: one watchdog tick adds at most this much,
# so that a stall of its own (no CPU, stopped, one callback that long) is not taken for a
# silent simulator; the world states sent meanwhile come after it (those its middleware missed
# while stopped are repaired at the writer's next heartbeat: 0.1 s with the lock-step
# profile, 3 s with Fast DDS's default).
SILENCE_PER_TICK = 0.5  # s
RESEND_AFTER = 0.25  # s without the next frame after which the last command is sent again


class ModelNode(Node):
    """Thin adapter between a core PushModel and the ROS graph."""

    def __init__(self):
        super().__init__("model")
        self.kind = declare(self, "model", "gating", require=one_of(model_kinds()))
        self.preset_name = declare(self, "preset", "default")
        self.snapshot_path = declare(self, "snapshot_path", "")
        if self.snapshot_path:
            try:
                checked_snapshot_path(self.snapshot_path)
            except SnapshotError as err:
                raise ParameterError(f"parameter snapshot_path: {err}") from None
        self.snapshot_every = declare(self, "snapshot_every_frames", 0, require=NON_NEGATIVE)
        self.frame_budget = declare(self, "frame_budget", 0.01, require=NON_NEGATIVE)
        marker_rate = declare(self, "marker_rate", 30.0, require=NON_NEGATIVE)
        self.marker_alpha = declare(self, "marker_alpha", 0.4)
        max_jump = declare(self, "max_jump", 0.05)
        max_turn = declare(self, "max_turn", 0.5)
        self.silence_timeout = declare(self, "silence_timeout", 5.0,
                                       require=NON_NEGATIVE)
        self.processing_delay = declare(self, "processing_delay", 0.0, require=NON_NEGATIVE)
        self.config = preset(self.preset_name)
        self.model = create_model(self.kind, self.config)
        self.stream = FrameStream(JumpLimits(max_jump, max_turn))
        self.marker_period = 1.0 / marker_rate if marker_rate > 0 else 0.0

        self.mode = LearningMode.from_code(0)
        self.world = None  # newest accepted world state (core)
        self.answered = False  # a command for self.world is known (sent or received)
        self.commands: dict[int, Action] = {}  # frame -> action applied, current run only
        self.pending = None  # (previous, newest) world: a transition awaiting its command
        self.open_loop_state = None  # last prediction, the next open-loop input
        self.open_loop_origin = None  # frame whose real state began the open-loop chain
        self.run: ScriptedRun | None = None
        self.pursuit: TargetPursuit | None = None
        self.goal_handle = None
        self.goal_done: Future | None = None
        self.goal_result = None
        self.counts = {"frames": 0, "learned": 0, "predicted": 0, "rejected": 0,
                       "overruns": 0, "episodes": 0, "snapshots": 0,
                       **dict.fromkeys(COUNTERS, 0)}
        self.warned_at: dict[str, float] = {}
        self.markers_at = -math.inf
        self.learned_at_snapshot = 0
        self.last_command = None  # the newest command this node sent, while unanswered
        self.stop_at = None  # (run, frame) a canceled goal's last move leads to: answered STOP
        self.command_sent_at = -math.inf
        self.world_at = time.monotonic()  # when the newest world state arrived
        self.watchdog_at = self.world_at  # when the watchdog last ran
        self.silence = 0.0  # s this process ran since the newest world state (SILENCE_PER_TICK)
        self.silent_since = None  # when the stream went silent, while reported as silent

        self.command_pub = self.create_publisher(ActuatorCommand, "actuator_command",
                                                 STREAM_QOS)
        self.prediction_pub = self.create_publisher(WorldState, "prediction", STREAM_QOS)
        self.marker_pub = self.create_publisher(MarkerArray, "prediction_markers", 10)
        self.status_pub = self.create_publisher(String, "model_status", 10)
        self.prediction_serializer = WorldSerializer()
        self.world_reader = WorldReader()
        # Raw, like the commands below: the frame is read straight from its bytes.
        self.create_subscription(WorldState, "world_state", self.on_world, STREAM_QOS,
                                 raw=True)
        # Raw: while this node drives, every message here is its own command coming back,
        # and is dropped without being deserialised.
        self.create_subscription(ActuatorCommand, "actuator_command", self.on_command,
                                 STREAM_QOS, raw=True)
        self.create_service(StartRun, "start_run", self.on_start_run)
        self.create_service(Trigger, "reset_model", self.on_reset_model)
        self.create_service(Snapshot, "save_model", self.on_save)
        self.create_service(Snapshot, "load_model", self.on_load)
        self.action_server = ActionServer(
            self, MoveToTarget, "move_to_target", execute_callback=self.execute_goal,
            goal_callback=self.on_goal_request,
            cancel_callback=lambda goal: CancelResponse.ACCEPT)
        self.status_stop = threading.Event()
        self.status_thread = threading.Thread(target=self.status_loop, name="model_status",
                                              daemon=True)
        self.create_timer(WATCHDOG_PERIOD, self.watchdog)

        if self.snapshot_path and Path(self.snapshot_path).is_file():
            self.model = type(self.model).load(self.snapshot_path)
            self.get_logger().info(f"resumed from snapshot {self.snapshot_path}: "
                                   f"{self.model.node_counts()}")
        self.get_logger().info(
            f"{self.kind} model, preset {self.preset_name!r}; frame budget "
            f"{self.frame_budget * 1e3:g} ms; snapshots "
            + (f"every {self.snapshot_every} learned frames to {self.snapshot_path}"
               if self.snapshot_every and self.snapshot_path else "on request"))

    # ------------------------------------------------------------------ helpers
    def warn(self, kind: str, text: str):
        """A warning at most every WARN_PERIOD s per kind (bad frames can come at 1 kHz)."""
        now = time.monotonic()
        if now - self.warned_at.get(kind, -math.inf) >= WARN_PERIOD:
            self.warned_at[kind] = now
            self.get_logger().warning(text)

    def start_episode(self, reason: str):
        self.model.reset_episode()
        self.commands.clear()
        self.pending = None
        self.open_loop_state = None
        self.counts["episodes"] += 1
        self.get_logger().debug(f"new episode: {reason}")

    # ------------------------------------------------------------------ the stream
    def on_world(self, data: bytes | WorldState):
        """A world state, serialized (from the subscription) or as a message."""
        started = time.perf_counter()
        self.world_at = time.monotonic()
        self.silence = 0.0
        if self.silent_since is not None:
            self.get_logger().info(f"world states resumed after "
                                   f"{self.world_at - self.silent_since:.1f} s of silence")
            self.silent_since = None
        self.counts["frames"] += 1
        try:
            world = self.read_world(data)
        except InvalidMessageError as err:
            self.reject(str(err))
            return
        decision = self.stream.classify(world)
        if decision.verdict is Verdict.REJECT:
            self.reject(decision.reason)
            return
        if decision.verdict is Verdict.REPLACE:
            self.replace(world)
            return
        if decision.verdict is Verdict.NEW_EPISODE:
            self.start_episode(decision.reason)
        previous = self.world if decision.verdict is Verdict.CONTINUE else None
        self.stream.accept(world)
        self.world = world
        self.answered = False
        self.last_command = None
        # A scripted command does not depend on what this frame teaches: send it first so
        # the simulator steps while the model learns (the model is still in the loop — the
        # next frame waits for the next command). A goal's action needs the updated model.
        scripted = self.pursuit is None
        action = self.issue_command(world) if scripted else None
        if self.processing_delay > 0:
            time.sleep(self.processing_delay)
        self.pending = None
        if previous is not None and self.mode.learn:
            commanded = self.commands.get(previous.frame)
            if commanded is None and world.applied is None:
                self.pending = (previous, world)  # learned when its command arrives
            else:
                self.learn(previous, commanded, world)
        if not scripted:
            action = self.issue_command(world)
        if action is not None and action.cmd == CMD_MOVE:
            self.predict(world, action)
        self.maybe_snapshot()
        elapsed = time.perf_counter() - started
        if self.frame_budget > 0 and elapsed > self.frame_budget:
            self.counts["overruns"] += 1
            self.warn("overrun", f"frame {world.frame} took {elapsed * 1e3:.1f} ms > budget "
                      f"{self.frame_budget * 1e3:g} ms ({self.counts['overruns']} overruns)")

    def read_world(self, data: bytes | WorldState):
        """The core world state of a world-state message or its bytes; InvalidMessageError
        (naming frame and run) for one no model may learn from."""
        if isinstance(data, bytes | bytearray):
            try:
                return self.world_reader.read(data)
            except InvalidMessageError:
                raise
            except ValueError:  # not little-endian CDR: rclpy's deserializer reads any
                data = deserialize_message(data, WorldState)
        try:
            return world_from_msg(data)
        except InvalidMessageError as err:
            raise InvalidMessageError(f"frame {data.frame} of run {data.run}: {err}") from None

    def learn(self, before, commanded: Action | None, after):
        """Learn the transition into ``after`` with the action the simulator applied, or not
        at all (core.transition), and count how it differed from ``commanded``."""
        learnable = learnable_action(commanded, after)
        if learnable.counter:
            self.counts[learnable.counter] += 1
        if learnable.action is not None:
            self.model.learn(before, learnable.action, after)
            self.counts["learned"] += 1

    def replace(self, world):
        """The simulator republished the frame it waits for (objects placed by set_pose).
        Its command, if already sent, acts on the new poses: predict again from them, unless
        an open-loop chain is already past its first frame (it does not read real states)."""
        self.stream.accept(world)
        self.world = world
        action = self.commands.get(world.frame)
        if action is None:
            self.drive()
            return
        if action.cmd != CMD_MOVE:
            return
        if self.mode.open_loop and self.open_loop_origin != world.frame:
            return
        self.open_loop_state = None
        self.predict(world, action)

    def reject(self, reason: str):
        self.counts["rejected"] += 1
        self.warn("reject", f"rejected a world state, learned nothing: {reason} "
                  f"({self.counts['rejected']} rejected)")

    def on_command(self, data: bytes):
        """A command applied for a frame. When another controller sent it, the model predicts
        the next frame now and learns the transition when the next frame is there — or now,
        if that frame overtook the command."""
        world, pending = self.world, self.pending
        if world is None or (self.answered and pending is None):
            return  # our own command echoed, or no frame waiting for one
        msg = deserialize_message(data, ActuatorCommand)
        current = msg.frame == world.frame and not self.answered
        late = pending is not None and msg.frame == pending[0].frame
        if not (current or late):
            return  # a command for a frame we did not see
        try:
            action = action_from_msg(msg)
        except InvalidMessageError as err:
            self.warn("command", f"ignored actuator command for frame {msg.frame}: {err}")
            return
        if late:
            self.pending = None
            self.learn(pending[0], action, pending[1])
            return
        self.commands[world.frame] = action
        self.answered = True
        self.predict(world, action)

    def drive(self):
        """Answer the newest world state now (a run or goal has just started, or a goal is
        being canceled) and predict the frame the command leads to."""
        world = self.world
        if world is None:
            return
        action = self.issue_command(world)
        if action is not None and action.cmd == CMD_MOVE:
            self.predict(world, action)

    def issue_command(self, world) -> Action | None:
        """Publish the command of the active goal or run for ``world`` (None if nothing
        drives the actuator or the frame is answered already)."""
        if self.answered:
            return None
        action = None
        if self.pursuit is not None:
            action = self.pursue(world)
        elif self.run is not None and self.run.answers(world):
            action = self.run.next_action(world)
            if self.run.done:
                self.run = None
        elif self.run is not None and self.run.left_behind(world):
            self.warn("left behind", f"run {world.run} began with {self.run.frames_left} "
                      f"frames of the scripted run of run {self.run.start[0]} left: dropped")
            self.run = None
        if self.stop_at is not None:  # the first unanswered frame after a canceled goal
            if action is None and self.stop_at == (world.run, world.frame):
                action = STOP
            self.stop_at = None
        if action is None:
            return None
        self.commands[world.frame] = action
        self.answered = True
        self.last_command = serialize_action(action, world.frame, world.time)
        self.command_sent_at = time.monotonic()
        self.command_pub.publish(self.last_command)
        return action

    def predict(self, world, action: Action):
        source = world
        if self.mode.open_loop and self.open_loop_state is not None:
            source = self.open_loop_state.with_objects(self.open_loop_state.objects,
                                                       frame=world.frame)
        else:
            self.open_loop_origin = world.frame
        predicted = self.model.predict(source, action)
        if self.mode.open_loop:
            self.open_loop_state = predicted
        self.counts["predicted"] += 1
        self.prediction_pub.publish(self.prediction_serializer.serialize(predicted))
        now = time.monotonic()
        if now - self.markers_at >= self.marker_period:
            self.markers_at = now
            self.marker_pub.publish(prediction_markers(predicted, self.marker_alpha))

    # ------------------------------------------------------------------ runs and goals
    def on_start_run(self, request, response):
        try:
            mode = LearningMode.from_code(request.mode)
            action = action_from_msg(request)
            run = ScriptedRun(action, request.frames, (request.run, request.frame))
        except (ValueError, InvalidMessageError) as err:
            response.success, response.message = False, f"run refused: {err}"
            return response
        if action.cmd in UNSUPPORTED_COMMANDS:
            response.success = False
            response.message = (f"run refused: cmd {action.cmd} "
                                f"({UNSUPPORTED_COMMANDS[action.cmd]}) is not supported by the "
                                "simulator (only NOTHING=0 and MOVE=1)")
            return response
        if self.pursuit is not None:
            response.success, response.message = False, "run refused: a goal is active"
            return response
        self.mode, self.run = mode, run
        self.open_loop_state = None
        response.success = True
        response.message = (f"{MODES[request.mode]} run of {request.frames} frames with "
                            f"action ({action.vx:g}, {action.vy:g}) from frame "
                            f"{request.frame} of run {request.run}")
        self.begin_driving()
        return response

    def on_goal_request(self, goal) -> GoalResponse:
        """A goal validate_goal refuses against the current world (unknown object, values
        out of range, no world yet) is rejected at goal time, its reason logged."""
        reason = validate_goal(goal_target(goal), goal.tolerance, goal.max_frames, self.world)
        if reason:
            self.get_logger().warning(f"move_to_target goal rejected: {reason}")
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    async def execute_goal(self, goal_handle):
        goal = goal_handle.request
        target = goal_target(goal)
        reason = validate_goal(target, goal.tolerance, goal.max_frames, self.world)
        if not reason and self.pursuit is not None:
            reason = "another goal is active"
        if not reason and self.run is not None:
            reason = f"another run is active: {self.describe_run()} (reset_model drops it)"
        if reason:
            goal_handle.abort()
            return MoveToTarget.Result(reached=False, message=f"goal rejected: {reason}")
        self.get_logger().info(f"move_to_target: {goal.object} -> ({goal.x:g}, {goal.y:g}, "
                               f"{goal.yaw:g}), tolerance {goal.tolerance:g}, "
                               f"at most {goal.max_frames} frames")
        self.mode = LearningMode.from_code(0)
        self.pursuit = TargetPursuit(target, goal.tolerance, goal.max_frames)
        self.goal_handle = goal_handle
        done = self.goal_done = Future()
        self.begin_driving()  # a goal already within tolerance is finished here, frames 0
        return await done

    def begin_driving(self):
        """Answer the waiting frame of a run or goal just begun. Its silence is counted from
        now: in lock-step the simulator publishes nothing while nothing drives, so the time
        the node was idle is no silence of the simulator's; counted on, it aborted a goal
        begun after an idle spell longer than silence_timeout at the first watchdog tick,
        before the simulator could answer the goal's first command."""
        self.silence = 0.0
        self.drive()

    def describe_run(self) -> str:
        """The active scripted run, in words."""
        run = self.run
        if run.started:
            return f"a scripted run with {run.frames_left} frames left"
        return (f"a scripted run of {run.frames_left} frames, waiting for frame {run.start[1]} "
                f"of run {run.start[0]}")

    def pursue(self, world):
        step = self.pursuit.step(world, self.model.act)
        feedback = MoveToTarget.Feedback(frame=self.pursuit.frames,
                                         position_error=step.position_error,
                                         orientation_error=step.orientation_error)
        self.goal_handle.publish_feedback(feedback)
        if self.goal_handle.is_cancel_requested:
            self.finish_goal("canceled", step, "canceled")
            return STOP
        if step.finished:
            self.finish_goal("succeed" if step.reached else "abort", step,
                             "" if step.reached else
                             f"not reached within {self.pursuit.max_frames} frames")
            return STOP
        return step.action

    def finish_goal(self, outcome: str, step, message: str):
        result = MoveToTarget.Result(reached=step.reached, frames=self.pursuit.frames,
                                     position_error=step.position_error,
                                     orientation_error=step.orientation_error, message=message)
        getattr(self.goal_handle, outcome)()
        self.get_logger().info(
            f"move_to_target {outcome}: reached={step.reached} after {self.pursuit.frames} "
            f"frames, errors {step.position_error:.4f} m / {step.orientation_error:.4f} rad")
        self.pursuit, self.goal_handle = None, None
        done, self.goal_done = self.goal_done, None
        done.set_result(result)

    def watchdog(self):
        """Send the last command again when its frame gets no successor (a command published
        before DDS matched the simulator is lost; the simulator ignores a second copy once it
        has stepped), and handle a goal canceled while no world state arrives."""
        now = time.monotonic()
        self.silence += min(now - max(self.watchdog_at, self.world_at), SILENCE_PER_TICK)
        self.watchdog_at = now
        if self.last_command is not None and now - self.command_sent_at > RESEND_AFTER:
            self.command_sent_at = now
            self.command_pub.publish(self.last_command)
        if self.goal_handle is not None and self.goal_handle.is_cancel_requested:
            self.cancel_now()
        self.check_silence(now)

    def check_silence(self, now: float):
        """Report a world-state stream that has stopped (simulator killed or paused): once
        this process has run ``silence_timeout`` s without a world state, a throttled warning
        with the time since the last frame, and a running goal aborted."""
        silent = now - self.world_at
        if self.world is None or self.silence_timeout <= 0 or \
                self.silence <= self.silence_timeout:
            return
        if self.silent_since is None:
            self.silent_since = self.world_at
        driving = (" while driving the actuator"
                   if self.run is not None or self.pursuit is not None else "")
        # throttled apart: an idle silence just reported must not hide the one that ends a goal
        self.warn("silence" + driving, f"no world state for {silent:.1f} s{driving} (last: frame "
                  f"{self.world.frame} of run {self.world.run}): is the simulator running?")
        if self.pursuit is not None:
            step = self.pursuit.judge(self.world)
            self.finish_goal("abort", step, f"no world state for {silent:.1f} s")

    def cancel_now(self):
        """Stop the actuator (the frame the simulator waits for, or the next one) and end the
        canceled goal now, without waiting for the next world state."""
        world = self.world
        if not self.answered:
            self.drive()  # answers the waiting frame with STOP and ends the goal
            return
        self.last_command = None  # no resend of the move that was sent before the cancel
        # The frame the move leads to is answered with STOP: sent now, for a simulator that
        # has published it already, and again when it arrives here (a lock-step simulator
        # ignores a command for a frame it has not published yet).
        self.stop_at = (world.run, world.frame + 1)
        self.command_pub.publish(serialize_action(STOP, world.frame + 1, world.time))
        self.finish_goal("canceled", self.pursuit.judge(world), "canceled")

    # ------------------------------------------------------------------ model services
    def on_reset_model(self, request, response):
        if self.pursuit is not None:
            response.success, response.message = False, "a goal is active"
            return response
        dropped = f"; dropped {self.describe_run()}" if self.run is not None else ""
        self.run = None
        self.model = create_model(self.kind, self.config)
        self.start_episode("model reset")
        self.learned_at_snapshot = self.counts["learned"]
        response.success, response.message = True, f"fresh {self.kind} model{dropped}"
        return response

    def _snapshot_file(self, request) -> str:
        path = request.path or self.snapshot_path
        if not path:
            raise SnapshotError("no path given and parameter snapshot_path is empty")
        return checked_snapshot_path(path)

    def on_save(self, request, response):
        try:
            path = self._snapshot_file(request)
            self.model.save(path)
        except (SnapshotError, OSError) as err:
            response.success, response.message = False, f"save failed: {err}"
        else:
            self.learned_at_snapshot = self.counts["learned"]
            self.counts["snapshots"] += 1
            response.success, response.message = True, f"saved to {path}"
        response.node_counts = json.dumps(self.model.node_counts(), sort_keys=True)
        return response

    def on_load(self, request, response):
        try:
            path = self._snapshot_file(request)
            self.model = type(self.model).load(path)
        except (SnapshotError, OSError, ValueError) as err:
            response.success, response.message = False, f"load failed: {err}"
        else:
            self.start_episode("snapshot loaded")
            response.success, response.message = True, f"loaded {path}"
            self.get_logger().info(f"loaded snapshot {path}: {self.model.node_counts()}")
        response.node_counts = json.dumps(self.model.node_counts(), sort_keys=True)
        return response

    def maybe_snapshot(self):
        if not (self.snapshot_every and self.snapshot_path):
            return
        if self.counts["learned"] - self.learned_at_snapshot < self.snapshot_every:
            return
        try:
            self.model.save(self.snapshot_path)
        except (SnapshotError, OSError) as err:
            self.warn("snapshot", f"periodic snapshot failed: {err}")
            return
        self.learned_at_snapshot = self.counts["learned"]
        self.counts["snapshots"] += 1

    def status_loop(self):
        """Publish model_status every STATUS_PERIOD s until stopped. A thread of its own, not
        an executor timer: a timer waits for the frame callback in progress, and an overloaded
        model (processing_delay, slow learning) would starve it."""
        while not self.status_stop.wait(STATUS_PERIOD):
            try:
                self.publish_status()
            except RuntimeError:  # the context went down under it (Ctrl-C / SIGTERM)
                if not rclpy.ok():
                    return
                # (else a model dict changed while read by this thread: the next one counts)

    def stop_status(self):
        self.status_stop.set()
        if self.status_thread.is_alive():
            self.status_thread.join(timeout=2.0)

    def publish_status(self):
        world, model = self.world, self.model
        status = dict(self.counts, model=self.kind, preset=self.preset_name,
                      run=world.run if world else None, frame=world.frame if world else None,
                      node_counts=model.node_counts(),
                      learned_since_snapshot=self.counts["learned"] - self.learned_at_snapshot,
                      driving="goal" if self.pursuit else "run" if self.run else "")
        self.status_pub.publish(String(data=json.dumps(status, sort_keys=True)))


def goal_target(goal: MoveToTarget.Goal) -> Target:
    """The Target a move_to_target goal names."""
    return Target(goal.object, goal.x, goal.y, goal.yaw)


def checked_snapshot_path(path: str) -> str:
    """``path`` when it can name a snapshot file: absolute (the node's working directory is
    nobody's choice) and without NUL (the C library would cut the path there)."""
    if "\x00" in path:
        raise SnapshotError(f"snapshot path {path!r} contains a NUL byte")
    if not Path(path).is_absolute():
        raise SnapshotError(f"snapshot path {path!r} is relative; give an absolute path")
    return path


def _final_snapshot(node: ModelNode) -> None:
    node.stop_status()
    if node.snapshot_path and node.snapshot_every:
        try:
            node.model.save(node.snapshot_path)
        except (SnapshotError, OSError) as err:
            node.get_logger().warning(f"final snapshot failed: {err}")


def main(args=None):
    return run_node(ModelNode, (ConfigError, SnapshotError, ValueError), "model", args,
                    started=lambda node: node.status_thread.start(), stopping=_final_snapshot)


if __name__ == "__main__":
    sys.exit(main())
