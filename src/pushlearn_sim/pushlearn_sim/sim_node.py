"""sim_node: the simulated world of thesis §5.1 as a ROS 2 node (replaces the Gazebo plug-in).

Publishes ``world_state`` (pushlearn_msgs/WorldState, once per control frame), ``/clock``
(simulated time) and ``scene_markers`` (visualization_msgs/MarkerArray); subscribes
``actuator_command`` (pushlearn_msgs/ActuatorCommand); offers the commands of thesis
Table 5.2 as services ``pause``, ``resume``, ``reset`` (std_srvs/Trigger) and ``set_pose``
(pushlearn_msgs/SetPose).

Modes (parameter ``mode``):

- ``lockstep``: publish frame k, wait for the command with ``frame == k``, apply it, step,
  publish frame k + 1. Commands for other frames are ignored. Nothing advances while no one
  subscribes to ``world_state``. While a node publishing ``actuator_command`` is matched
  (a controller, even an idle or stopped one: DDS keeps a stopped process matched until its
  lease ends, 20 s in Fast DDS), the world waits for its command however long it takes and
  warns every 10 s with the frame and the silent publishers: it never steps past a frame the
  controller has not answered. Only while none is matched, after ``command_timeout`` s
  without the awaited command the world steps with zero velocity (one warning per run), and
  the world state says so (``applied_status`` TIMED_OUT, learned by no model).
- ``realtime``: step every ``physics_step * steps_per_frame / real_time_factor`` s of wall
  time (``real_time_factor`` 0 = as fast as possible) with the latest command, like the
  asynchronous interface of the thesis (§5.1.2, source 3). While it cannot hold that rate it
  warns every 2 s with the achieved rate and the count of late frames.

Parameters (defaults): scenario (thesis; shipped name or file), mode (lockstep),
physics_step (0.001 s), steps_per_frame (10), max_speed (0.5 m/s), command_timeout (1.0 s,
0 = wait forever), real_time_factor (1.0), pose_decimals (-1 = unrounded; thesis: 3),
command_jitter_steps (0) and seed (0) for the reproducible command delay of the physics
core, marker_rate (10 Hz of wall time, 0 = no markers), wait_for_recorder (false; lock-step
steps past a frame only once the recorder reported it written, see recorder_gate).

``set_pose`` with position z = 0 places the object resting on the table; in lock-step the
awaited frame is published again so that the controller sees the new pose before answering.
Poses beyond the workspace (``pushlearn_common.plausibility``: |x|, |y| <= 10 m) or with a
quaternion that cannot be normalised are refused (``success: false``, one line naming the
bound); a quaternion is normalised without overflow. Parameters and scenario files outside
the plausibility bounds stop the node at start-up with one ``cannot start:`` line. When a
step produces an implausible world (not finite, beyond the workspace), the physics core
restores the last plausible state and the node warns once per run; ``reset`` restores the
scenario exactly whatever happened before.
MOVE commands set the planar velocity; NOTHING stops the actuator, GRAB and RELEASE are not
supported (warning, stop). Non-finite velocities stop the actuator with a warning. Every world
state carries what was applied to reach it from the frame before (``applied_status``,
``applied_cmd``, ``applied_velocity`` after capping): NONE for frame 0 and a republished
frame, else ANSWERED, CAPPED, TIMED_OUT, UNSUPPORTED, NON_FINITE, or RESTORED when the step
gave an implausible world and the physics core put the previous state back.
"""

from __future__ import annotations

import math
import sys
import time

from pushlearn_common.applied_status import (
    APPLIED_ANSWERED,
    APPLIED_CAPPED,
    APPLIED_NON_FINITE,
    APPLIED_NONE,
    APPLIED_RESTORED,
    APPLIED_TIMED_OUT,
    APPLIED_UNSUPPORTED,
)
from pushlearn_common.cdr import (
    AppliedFields,
    WorldStateEncoder,
    decode_actuator_command,
    encode_clock,
)
from pushlearn_common.executor_loop import run_node
from pushlearn_common.plausibility import Range, check_number
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from pushlearn_msgs.msg import ActuatorCommand, WorldState
from pushlearn_msgs.srv import SetPose

from .markers import SceneMarkers
from .physics import CommandStatus, PoseError, ScenarioError, World, load_scenario
from .recorder_gate import RecorderGate

MODES = ("lockstep", "realtime")
WATCHDOG_PERIOD = 0.05  # s of wall time between lock-step timeout / subscriber checks
REJECTED_WARNING_PERIOD = 1.0  # s of wall time between warnings about rejected commands
RATE_WINDOW = 2.0  # s of wall time over which realtime mode measures its achieved rate
RATE_SHORTFALL = 0.95  # realtime mode warns below this fraction of its target rate
LATE_FACTOR = 1.5  # a frame is late when it follows the previous one after 1.5 periods
# The node's own parameters; those of the world (physics_step, steps_per_frame, max_speed,
# command_jitter_steps, seed) are checked by the physics core against the plausibility
# bounds, the scenario by its loader.
NODE_PARAMETER_RANGES = {
    "command_timeout": Range(0.0, 3600.0, "s"),  # 0: wait forever
    "real_time_factor": Range(0.0, 1e6),  # 0: as fast as possible
    "marker_rate": Range(0.0, 1000.0, "Hz"),  # 0: no markers
}

WAIT_WARNING_PERIOD = 10.0  # s of wall time between warnings about a silent controller
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"  # rclpy's node name of an endpoint of no known node
NOT_STEPPED = AppliedFields(APPLIED_NONE, ActuatorCommand.NOTHING, 0.0, 0.0)
MOVE_STATUS = {CommandStatus.ACCEPTED: APPLIED_ANSWERED, CommandStatus.CAPPED: APPLIED_CAPPED,
               CommandStatus.REJECTED: APPLIED_NON_FINITE}


def applied_status(command, status: CommandStatus) -> int:
    """WorldState.applied_status of a step with ``command`` ((cmd, vx, vy), or None when no
    command answered the frame) that the world took with ``status``."""
    if command is None:
        return APPLIED_TIMED_OUT
    if command[0] == ActuatorCommand.MOVE:
        return MOVE_STATUS[status]
    return APPLIED_ANSWERED if command[0] == ActuatorCommand.NOTHING else APPLIED_UNSUPPORTED


class RateMonitor:
    """Achieved frame rate of realtime mode over windows of ``window`` s of wall time.

    ``tick(now)`` counts one frame; at the end of a window in which fewer than
    ``RATE_SHORTFALL`` of the target rate were achieved it returns (achieved frames/s,
    late frames in the window, late frames in total), else None. A frame is late when it
    comes more than ``LATE_FACTOR`` periods after the previous one."""

    def __init__(self, period: float, window: float = RATE_WINDOW):
        if not (period > 0 and window > 0):
            raise ValueError(f"period and window must be > 0, got {period} and {window}")
        self.period, self.window = period, window
        self.started = self.last = None
        self.frames = self.late = self.late_total = 0

    def restart(self):
        """Forget the current window (the simulator was paused); the total stays."""
        self.started = self.last = None
        self.frames = self.late = 0

    def tick(self, now: float):
        if self.started is None:
            self.started = self.last = now
            return None
        if now - self.last > LATE_FACTOR * self.period:
            self.late += 1
            self.late_total += 1
        self.last = now
        self.frames += 1
        elapsed = now - self.started
        if elapsed < self.window:
            return None
        rate, late = self.frames / elapsed, self.late
        self.started, self.frames, self.late = now, 0, 0
        if rate >= RATE_SHORTFALL / self.period:
            return None
        return rate, late, self.late_total

# Reliable, and deep enough that a subscriber that falls behind the lock-step loop for a
# while (a recorder under load) still gets every frame: with KEEP_LAST the writer's history
# is all a late reader can be repaired from (1,000 frames ≈ 2 MB).
STATE_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                       reliability=ReliabilityPolicy.RELIABLE)
MARKER_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                        reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)


class SimNode(Node):
    """Thin adapter between the physics core (pushlearn_sim.physics.World) and ROS 2."""

    def __init__(self):
        super().__init__("sim")
        scenario_name = self.declare_parameter("scenario", "thesis").value
        self.mode = self.declare_parameter("mode", "lockstep").value
        physics_step = self.declare_parameter("physics_step", 0.001).value
        steps_per_frame = self.declare_parameter("steps_per_frame", 10).value
        max_speed = self.declare_parameter("max_speed", 0.5).value
        self.command_timeout = self.declare_parameter("command_timeout", 1.0).value
        self.real_time_factor = self.declare_parameter("real_time_factor", 1.0).value
        pose_decimals = self.declare_parameter("pose_decimals", -1).value
        jitter = self.declare_parameter("command_jitter_steps", 0).value
        seed = self.declare_parameter("seed", 0).value
        marker_rate = self.declare_parameter("marker_rate", 10.0).value
        wait_for_recorder = self.declare_parameter("wait_for_recorder", False).value

        if self.mode not in MODES:
            raise ValueError(f"parameter mode must be one of {', '.join(MODES)}, "
                             f"got {self.mode!r}")
        for name, value in (("command_timeout", self.command_timeout),
                            ("real_time_factor", self.real_time_factor),
                            ("marker_rate", marker_rate)):
            check_number(value, f"parameter {name}", NODE_PARAMETER_RANGES[name])
        scenario = load_scenario(scenario_name)
        self.world = World(scenario, physics_step=physics_step, steps_per_frame=steps_per_frame,
                           max_speed=max_speed, command_jitter_steps=jitter, seed=seed)
        self.state_encoder = WorldStateEncoder(
            scenario.objects, None if pose_decimals < 0 else pose_decimals)
        self.scene_markers = SceneMarkers(scenario.objects)
        self.marker_period = 1.0 / marker_rate if marker_rate > 0 else math.inf

        self.state_pub = self.create_publisher(WorldState, "world_state", STATE_QOS)
        self.clock_pub = self.create_publisher(Clock, "/clock", STATE_QOS)
        self.marker_pub = self.create_publisher(MarkerArray, "scene_markers", MARKER_QOS)
        self.command_sub = self.create_subscription(ActuatorCommand, "actuator_command",
                                                    self.on_command, STATE_QOS, raw=True)
        self.create_service(Trigger, "pause", self.on_pause)
        self.create_service(Trigger, "resume", self.on_resume)
        self.create_service(Trigger, "reset", self.on_reset)
        self.create_service(SetPose, "set_pose", self.on_set_pose)

        self.paused = False
        self.command = None  # realtime: latest command (cmd, vx, vy), None before the first
        self.held_command = None  # lockstep: the awaited command, received while paused
        self.applied = NOT_STEPPED  # what reached the current frame (WorldState.applied_*)
        self.wait_warned_at = -math.inf  # lockstep: last warning about a silent controller
        self.published_at = time.monotonic()
        self.markers_at = -math.inf
        self.timeout_warned_run = None
        self.rejected_warned_at = -math.inf
        self.unsupported_warned = set()
        self.restores_seen = 0
        self.restore_warned_run = None
        self.subscribers = 0  # lockstep: world_state subscribers at the last check
        self.recorder_gate = RecorderGate(self, wait_for_recorder and self.mode == "lockstep",
                                          self.step)

        if self.mode == "lockstep":
            self.create_timer(WATCHDOG_PERIOD, self.lockstep_watchdog)
        else:
            period = (self.world.frame_period / self.real_time_factor
                      if self.real_time_factor > 0 else 0.0)
            self.rate_monitor = RateMonitor(period) if period > 0 else None
            self.create_timer(period, self.realtime_tick)
        self.publish_frame()
        self.get_logger().info(
            f"scenario {scenario.name!r} ({', '.join(scenario.names)}) from {scenario.source}; "
            f"mode {self.mode}, {self.world.steps_per_frame} x {self.world.physics_step:g} s "
            f"per frame, max speed {self.world.max_speed:g} m/s")

    # ------------------------------------------------------------------ publishing
    def publish_frame(self):
        snapshot = self.world.snapshot()
        self.state_pub.publish(self.state_encoder.encode(snapshot, self.applied))
        self.clock_pub.publish(encode_clock(snapshot.time))
        now = time.monotonic()
        self.published_at = now
        self.wait_warned_at = -math.inf
        if now - self.markers_at >= self.marker_period:
            self.marker_pub.publish(self.scene_markers.build(snapshot))
            self.markers_at = now

    def step(self, command):
        """Advance one frame with ``command`` (cmd, vx, vy), or with zero velocity when it is
        None (no command answered the frame), and publish the frame with what was applied."""
        cmd, vx, vy = command if command is not None else (ActuatorCommand.NOTHING, 0.0, 0.0)
        velocity = self.command_velocity(cmd, vx, vy)
        restores = self.world.restores
        status = self.world.step(*velocity)
        reason = (APPLIED_RESTORED if self.world.restores > restores
                  else applied_status(command, status))
        self.applied = AppliedFields(reason, cmd, *self.world.velocity)
        if status is CommandStatus.REJECTED:
            now = time.monotonic()
            if now - self.rejected_warned_at >= REJECTED_WARNING_PERIOD:
                self.get_logger().warning(
                    f"rejected non-finite actuator velocity {velocity}; actuator stopped")
                self.rejected_warned_at = now
        self.report_restores()
        self.publish_frame()

    def report_restores(self):
        """Warn (once per run) when the physics core restored its last plausible state."""
        if self.world.restores == self.restores_seen:
            return
        self.restores_seen = self.world.restores
        if self.restore_warned_run != self.world.run:
            self.restore_warned_run = self.world.run
            self.get_logger().warning(f"{self.world.last_restore} (warned once per run; "
                                      f"{self.world.restores} restores so far)")

    # ------------------------------------------------------------------ commands
    def command_velocity(self, cmd: int, vx: float, vy: float):
        """Planar velocity a command asks for; anything but MOVE stops the actuator."""
        if cmd == ActuatorCommand.MOVE:
            return (vx, vy)
        if cmd != ActuatorCommand.NOTHING and cmd not in self.unsupported_warned:
            self.unsupported_warned.add(cmd)
            self.get_logger().warning(
                f"actuator command {cmd} is not supported (only NOTHING=0 and MOVE=1); "
                "actuator stopped")
        return (0.0, 0.0)

    def on_command(self, data: bytes):
        """A serialized ActuatorCommand (decoded without building a message object)."""
        try:
            cmd, vx, vy, frame = decode_actuator_command(data)
        except ValueError:
            msg = deserialize_message(data, ActuatorCommand)
            cmd, vx, vy, frame = msg.cmd, msg.direction.x, msg.direction.y, msg.frame
        if self.mode == "realtime":
            self.command = (cmd, vx, vy)
            return
        if frame != self.world.frame:
            return  # answers a frame that has passed (or not come yet): ignored
        if self.paused:
            self.held_command = (cmd, vx, vy)
            return
        if self.recorder_gate.allows((cmd, vx, vy)):
            self.step((cmd, vx, vy))

    def lockstep_watchdog(self):
        if self.paused:
            return
        subscribers = self.state_pub.get_subscription_count()
        if subscribers > self.subscribers:
            self.subscribers = subscribers
            self.publish_frame()  # a new subscriber has not seen the awaited frame
            return
        self.subscribers = subscribers
        if self.recorder_gate.held is not None:
            self.recorder_gate.release()  # steps once the recorder has the frame
            return
        if subscribers == 0:
            self.published_at = time.monotonic()
            return
        now = time.monotonic()
        if self.command_timeout <= 0 or now - self.published_at <= self.command_timeout:
            return
        if self.command_sub.get_publisher_count() > 0:
            self.warn_silent_controller(now)
            return
        if self.timeout_warned_run != self.world.run:
            self.timeout_warned_run = self.world.run
            self.get_logger().warning(
                f"no command for frame {self.world.frame} within {self.command_timeout:g} s "
                "and no actuator_command publisher; stepping with zero velocity (warned once "
                "per run)")
        self.step(None)

    def warn_silent_controller(self, now: float):
        """Every WAIT_WARNING_PERIOD s: the awaited frame, how long it has waited and the
        nodes publishing actuator_command that have not answered it."""
        if now - self.wait_warned_at < WAIT_WARNING_PERIOD:
            return
        self.wait_warned_at = now
        infos = self.get_publishers_info_by_topic(self.command_sub.topic_name)
        publishers = sorted({f"{info.node_namespace.rstrip('/')}/{info.node_name}"
                             for info in infos if info.node_name != UNKNOWN_NODE})
        unnamed = sum(info.node_name == UNKNOWN_NODE for info in infos)
        if unnamed:  # its node's name has not reached this node's graph yet
            publishers.append(f"{unnamed} of a node not yet named")
        self.get_logger().warning(
            f"frame {self.world.frame} of run {self.world.run} has waited "
            f"{now - self.published_at:.1f} s for its command; actuator_command publishers "
            f"{', '.join(publishers) or '(unknown)'} are matched but silent: waiting for them "
            "(command_timeout steps the world only while no publisher is matched)")

    def realtime_tick(self):
        if self.rate_monitor is None:
            if not self.paused:
                self.step(self.command)
            return
        if self.paused:
            self.rate_monitor.restart()
            return
        self.step(self.command)
        shortfall = self.rate_monitor.tick(time.monotonic())
        if shortfall is not None:
            rate, late, late_total = shortfall
            self.get_logger().warning(
                f"realtime mode behind its rate: {rate:.1f} of "
                f"{1.0 / self.rate_monitor.period:.1f} frames/s in the last "
                f"{self.rate_monitor.window:g} s, {late} late frames ({late_total} in total)")

    # ------------------------------------------------------------------ services
    def on_pause(self, request, response):
        self.paused = True
        response.success = True
        response.message = f"paused at frame {self.world.frame} of run {self.world.run}"
        return response

    def on_resume(self, request, response):
        self.paused = False
        self.published_at = time.monotonic()
        response.success = True
        response.message = f"resumed at frame {self.world.frame} of run {self.world.run}"
        if self.held_command is not None:
            command, self.held_command = self.held_command, None
            if self.recorder_gate.allows(command):
                self.step(command)
        return response

    def on_reset(self, request, response):
        self.world.reset()
        self.command = None
        self.held_command = None
        self.recorder_gate.drop()
        self.applied = NOT_STEPPED
        self.markers_at = -math.inf
        self.publish_frame()
        response.success = True
        response.message = f"run {self.world.run} started"
        self.get_logger().info(response.message)
        return response

    def on_set_pose(self, request, response):
        p, q = request.pose.position, request.pose.orientation
        try:
            applied = self.world.set_pose(request.name, p.x, p.y, None if p.z == 0.0 else p.z,
                                          (q.x, q.y, q.z, q.w))
        except PoseError as err:
            self.report_restores()
            response.success = False
            response.message = str(err)
            self.get_logger().warning(f"set_pose refused: {err}")
            return response
        self.markers_at = -math.inf
        if self.mode == "lockstep":
            self.applied = NOT_STEPPED  # no step led to the teleported poses
            self.publish_frame()  # the awaited frame again, showing the new pose
        response.success = True
        response.message = (f"{request.name} placed at ({p.x:g}, {p.y:g}) with orientation "
                            f"({', '.join(f'{v:.6g}' for v in applied)})")
        return response


def main(args=None):
    return run_node(SimNode, (ScenarioError, ValueError, ParameterException), "sim", args,
                    describe=lambda err: f"{type(err).__name__}: {err}",
                    stopping=lambda node: node.world.close())


if __name__ == "__main__":
    sys.exit(main())
