"""sim_node in its own process: lock-step exchange, services (thesis Table 5.2), markers,
realtime mode, command timeout, bad input and refusing bad scenarios."""

import math
import time

import pytest
import rclpy
from conftest import installed_executable
from geometry_msgs.msg import Pose
from pushlearn_sim.physics import World, load_scenario
from pushlearn_sim.sim_node import RateMonitor
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
from visualization_msgs.msg import Marker, MarkerArray

from pushlearn_msgs.msg import ActuatorCommand, WorldState
from pushlearn_msgs.srv import SetPose

QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
STARTED = "scenario 'thesis'"


class Client:
    """A node in the test process (own context) with helpers to wait and call services."""

    def __init__(self, domain):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("sim_test_client", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.states = []
        self.commands = self.node.create_publisher(ActuatorCommand, "actuator_command", QOS)

    def follow_states(self, on_state=None):
        def callback(msg):
            self.states.append(msg)
            if on_state:
                on_state(msg)
        self.node.create_subscription(WorldState, "world_state", callback, QOS)

    def spin_until(self, predicate, timeout=20.0):
        deadline = time.monotonic() + timeout
        while not predicate() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
        return predicate()

    def spin_for(self, seconds):
        self.spin_until(lambda: False, seconds)

    def call(self, srv_type, name, request, timeout=20.0):
        client = self.node.create_client(srv_type, name)
        assert client.wait_for_service(timeout_sec=timeout), f"service {name} not available"
        future = client.call_async(request)
        assert self.spin_until(future.done, timeout), f"no answer from {name}"
        return future.result()

    def command(self, frame, vx=0.0, vy=0.5, cmd=ActuatorCommand.MOVE):
        msg = ActuatorCommand(cmd=cmd, frame=frame)
        msg.direction.x, msg.direction.y = float(vx), float(vy)
        self.commands.publish(msg)

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def client(ros_domain):
    c = Client(ros_domain)
    yield c
    c.close()


def start_sim(start_process, *params):
    args = [installed_executable("pushlearn_sim", "sim_node"), "--ros-args"]
    for param in params:
        args += ["-p", param]
    sim = start_process(args, name="sim_node")
    assert sim.wait_for_output(STARTED, timeout=30), sim.output()
    return sim


def stop_cleanly(sim):
    assert sim.stop() == 0, sim.output()
    assert "Traceback" not in sim.output(), sim.output()


def pose(x, y, qz=0.0, qw=1.0):
    p = Pose()
    p.position.x, p.position.y = x, y
    p.orientation.z, p.orientation.w = qz, qw
    return p


def model(state, name):
    return next(m for m in state.models if m.name == name)


def test_lockstep_exchange_of_150_frames_equals_the_physics_core(start_process, client):
    sim = start_sim(start_process, "command_timeout:=0.0")

    def answer(msg):
        if msg.frame < 150:
            client.command(msg.frame)

    client.follow_states(answer)
    assert client.spin_until(lambda: client.states and client.states[-1].frame >= 150, 60)
    frames = [s.frame for s in client.states]
    assert sorted(set(frames)) == list(range(151))
    assert all(b - a in (0, 1) for a, b in zip(frames, frames[1:], strict=False))
    last = client.states[-1]
    assert last.header.frame_id == "world" and last.run == 0
    assert (last.header.stamp.sec, last.header.stamp.nanosec) == (1, 500_000_000)
    with World(load_scenario("thesis")) as world:
        for _ in range(150):
            world.step(0.0, 0.5)
        expected = world.snapshot()
    for i, spec in enumerate(expected.objects):
        p = model(last, spec.name).pose.position
        assert [p.x, p.y, p.z] == expected.positions[i].tolist()  # bit-identical
    assert model(last, "blue").pose.position.y == pytest.approx(0.825, abs=0.005)
    stop_cleanly(sim)


def test_bad_and_stale_commands_do_not_crash_or_corrupt_the_world(start_process, client):
    sim = start_sim(start_process, "command_timeout:=0.0")
    client.follow_states()
    assert client.spin_until(lambda: client.states)

    def next_state(frame, **command):
        client.command(frame, **command)
        assert client.spin_until(lambda: client.states[-1].frame == frame + 1), sim.output()
        return model(client.states[-1], "actuator").pose.position

    def applied():
        """What the newest world state says was applied to reach it."""
        state = client.states[-1]
        return (state.applied_status, state.applied_cmd, state.applied_velocity.x,
                state.applied_velocity.y)

    client.command(7)  # not the awaited frame: ignored
    client.spin_for(0.5)
    assert client.states[-1].frame == 0
    assert applied() == (WorldState.APPLIED_NONE, ActuatorCommand.NOTHING, 0.0, 0.0)
    start = next_state(0)  # moves 5 mm
    assert start.y == pytest.approx(0.005)
    assert applied() == (WorldState.APPLIED_ANSWERED, ActuatorCommand.MOVE, 0.0, 0.5)
    stopped = next_state(1, vx=math.nan)
    assert (stopped.x, stopped.y) == (start.x, start.y)
    assert sim.wait_for_output("rejected non-finite actuator velocity")
    assert applied() == (WorldState.APPLIED_NON_FINITE, ActuatorCommand.MOVE, 0.0, 0.0)
    inf = next_state(2, vy=math.inf)
    assert inf.y == start.y
    assert applied() == (WorldState.APPLIED_NON_FINITE, ActuatorCommand.MOVE, 0.0, 0.0)
    grab = next_state(3, cmd=ActuatorCommand.GRAB)
    assert grab.y == start.y
    assert sim.wait_for_output("actuator command 2 is not supported")
    assert applied() == (WorldState.APPLIED_UNSUPPORTED, ActuatorCommand.GRAB, 0.0, 0.0)
    capped = next_state(4, vx=3.0, vy=4.0)  # capped at 0.5 m/s: 3 mm, 4 mm
    assert (capped.x, capped.y - start.y) == pytest.approx((0.003, 0.004))
    assert applied()[:2] == (WorldState.APPLIED_CAPPED, ActuatorCommand.MOVE)
    assert applied()[2:] == pytest.approx((0.3, 0.4))
    far = next_state(5, vy=999.0)  # capped to exactly the speed of a (0, 0.5) push
    assert applied() == (WorldState.APPLIED_CAPPED, ActuatorCommand.MOVE, 0.0, 0.5)
    assert far.y - capped.y == pytest.approx(0.005)

    late = []  # a subscriber joining mid-run gets the awaited frame without any command
    client.node.create_subscription(WorldState, "world_state", late.append, QOS)
    assert client.spin_until(lambda: late)
    assert late[0].frame == 6 and client.states[-1].frame == 6
    assert late[0].applied_status == WorldState.APPLIED_CAPPED  # the same frame, as it was
    stop_cleanly(sim)


def test_services_and_markers(start_process, client):
    sim = start_sim(start_process, "command_timeout:=0.0")
    markers = []
    client.node.create_subscription(MarkerArray, "scene_markers", markers.append, LATCHED)
    client.follow_states()
    assert client.spin_until(lambda: markers and client.states)
    kinds = {m.text: (m.type, m.scale.x, m.scale.y) for m in markers[-1].markers}
    assert kinds == {"actuator": (Marker.SPHERE, 0.05, 0.05), "blue": (Marker.CUBE, 0.5, 0.1)}

    reply = client.call(SetPose, "set_pose", SetPose.Request(name="green", pose=pose(0, 0)))
    assert not reply.success and "known objects: actuator, blue" in reply.message
    reply = client.call(SetPose, "set_pose", SetPose.Request(name="blue",
                                                             pose=pose(0, 0, 0.0, 0.0)))
    assert not reply.success and "zero quaternion" in reply.message
    seen = len(client.states)
    reply = client.call(SetPose, "set_pose", SetPose.Request(name="blue",
                                                             pose=pose(0.3, 0.5, 2.0, 2.0)))
    assert reply.success, reply.message
    assert client.spin_until(lambda: len(client.states) > seen)  # the awaited frame again
    replaced = client.states[-1]
    blue = model(replaced, "blue").pose
    assert replaced.frame == 0 and (blue.position.x, blue.position.y) == (0.3, 0.5)
    assert replaced.applied_status == WorldState.APPLIED_NONE  # no step led to the new pose
    assert blue.position.z == pytest.approx(0.05)
    assert (blue.orientation.z, blue.orientation.w) == pytest.approx((0.5**0.5, 0.5**0.5))

    assert client.call(Trigger, "pause", Trigger.Request()).success
    client.command(0)
    client.spin_for(0.5)
    assert client.states[-1].frame == 0  # paused: the command is held
    assert client.call(Trigger, "resume", Trigger.Request()).success
    assert client.spin_until(lambda: client.states[-1].frame == 1)

    reply = client.call(Trigger, "reset", Trigger.Request())
    assert reply.success and "run 1" in reply.message
    assert client.spin_until(lambda: client.states[-1].run == 1)
    first = client.states[-1]
    blue = model(first, "blue").pose
    assert first.frame == 0 and (blue.position.x, blue.position.y) == (0.0, 0.25)
    assert (blue.orientation.z, blue.orientation.w) == (0.0, 1.0)
    stop_cleanly(sim)


def test_realtime_mode_advances_without_commands(start_process, client):
    sim = start_sim(start_process, "mode:=realtime", "pose_decimals:=3")
    clocks = []
    client.node.create_subscription(Clock, "/clock", clocks.append, QOS)
    client.follow_states()
    assert client.spin_until(lambda: len(client.states) >= 20)
    frames = [s.frame for s in client.states]
    assert frames == sorted(frames) and frames[-1] > frames[0]
    assert clocks and clocks[-1].clock.nanosec + 1e9 * clocks[-1].clock.sec > 0
    assert client.states[-1].applied_status == WorldState.APPLIED_TIMED_OUT  # no command yet
    client.command(0, vy=0.5)  # any frame number: realtime applies the latest command
    assert client.spin_until(lambda: model(client.states[-1], "actuator").pose.position.y > 0.02)
    assert client.states[-1].applied_status == WorldState.APPLIED_ANSWERED
    assert client.states[-1].applied_velocity.y == 0.5
    y = model(client.states[-1], "actuator").pose.position.y
    assert y == round(y, 3)  # pose_decimals

    assert client.call(Trigger, "pause", Trigger.Request()).success
    client.spin_for(0.3)
    paused_at = client.states[-1].frame
    client.spin_for(0.5)
    assert client.states[-1].frame == paused_at
    assert client.call(Trigger, "resume", Trigger.Request()).success
    assert client.spin_until(lambda: client.states[-1].frame > paused_at + 5)
    stop_cleanly(sim)


def test_rate_monitor_reports_the_achieved_rate_and_late_frames():
    monitor = RateMonitor(period=0.01, window=0.999)  # (the frame times are not exact)
    assert monitor.tick(0.0) is None
    for i in range(1, 101):  # 100 frames/s: on time
        assert monitor.tick(i * 0.01) is None
    # The next window: 25 frames 0.04 s apart (25 frames/s, every one late).
    reports = [monitor.tick(1.0 + i * 0.04) for i in range(1, 26)]
    assert reports[:-1] == [None] * 24
    rate, late, late_total = reports[-1]
    assert rate == pytest.approx(25.0) and late == 25 and late_total == 25
    monitor.restart()  # paused: the gap is no late frame
    assert monitor.tick(10.0) is None
    # 1.4 periods apart: behind the rate (71 frames/s) but no frame late.
    reports = [monitor.tick(10.0 + i * 0.014) for i in range(1, 73)]
    assert reports[:-1] == [None] * 71
    rate, late, late_total = reports[-1]
    assert rate == pytest.approx(72 / 1.008) and late == 0 and late_total == 25
    with pytest.raises(ValueError):
        RateMonitor(period=0.0)


def test_realtime_mode_warns_when_it_cannot_hold_its_rate(start_process, client):
    sim = start_sim(start_process, "mode:=realtime", "real_time_factor:=1000.0")
    assert sim.wait_for_output("realtime mode behind its rate", 20), sim.output()
    line = next(x for x in sim.output().splitlines() if "behind its rate" in x)
    assert "of 100000.0 frames/s in the last 2 s" in line and "late frames" in line, line
    stop_cleanly(sim)


def test_command_timeout_steps_with_zero_velocity_and_warns_once_per_run(start_process, client):
    sim = start_sim(start_process, "command_timeout:=0.2")
    client.node.destroy_publisher(client.commands)  # no controller in the graph
    client.follow_states()  # never answers
    assert client.spin_until(lambda: client.states and client.states[-1].frame >= 3)
    actuator = model(client.states[-1], "actuator").pose.position
    assert (actuator.x, actuator.y) == (0.0, 0.0)
    assert client.states[-1].applied_status == WorldState.APPLIED_TIMED_OUT
    assert client.states[-1].applied_cmd == ActuatorCommand.NOTHING
    assert client.call(Trigger, "reset", Trigger.Request()).success
    assert client.spin_until(lambda: client.states[-1].run == 1 and client.states[-1].frame >= 3)
    assert sim.output().count("no command for frame") == 2, sim.output()
    stop_cleanly(sim)


def all_finite(state):
    values = [v for m in state.models for v in (
        m.pose.position.x, m.pose.position.y, m.pose.position.z, m.pose.orientation.x,
        m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w, m.lin_vel.x,
        m.lin_vel.y, m.lin_vel.z, m.ang_vel.x, m.ang_vel.y, m.ang_vel.z)]
    return all(math.isfinite(v) for v in values)


def test_implausible_poses_never_reach_the_world_and_reset_restores_the_scenario(
        start_process, client):
    """Issue 13: a quaternion whose norm overflows, a pose beyond the workspace and an
    actuator driven out of it leave no NaN in any world state, and after ``reset`` a centre
    push is bit-identical to one in a fresh world."""
    sim = start_sim(start_process, "command_timeout:=0.0")
    client.follow_states()
    assert client.spin_until(lambda: client.states)

    def push(frames, vx=0.0, vy=0.5):
        for _ in range(frames):
            frame = client.states[-1].frame
            client.command(frame, vx, vy)
            assert client.spin_until(lambda f=frame: client.states[-1].frame == f + 1), \
                sim.output()

    def set_pose(name, x, y, quaternion=(0.0, 0.0, 0.0, 1.0)):
        request = SetPose.Request(name=name, pose=pose(x, y))
        o = request.pose.orientation
        o.x, o.y, o.z, o.w = quaternion
        seen = len(client.states)
        reply = client.call(SetPose, "set_pose", request)
        if reply.success:  # lock-step: the awaited frame again, with the new pose
            assert client.spin_until(lambda: len(client.states) > seen)
        return reply

    reply = set_pose("blue", 0.0, 0.25, (1e200,) * 4)
    assert reply.success and "orientation (0.5, 0.5, 0.5, 0.5)" in reply.message, reply.message
    o = model(client.states[-1], "blue").pose.orientation
    assert (o.x, o.y, o.z, o.w) == (0.5, 0.5, 0.5, 0.5)
    push(51)

    reply = set_pose("blue", 1e6, 0.25)
    assert not reply.success
    assert reply.message == "pose of 'blue': position.x must be in [-10, 10] m, got 1e+06"
    assert sim.wait_for_output("set_pose refused: pose of 'blue': position.x")

    assert set_pose("actuator", 9.999, 0.0).success
    push(3, vx=0.5, vy=0.0)  # would leave the workspace: the last plausible state stays
    assert [model(s, "actuator").pose.position.x for s in client.states[-3:]] == [9.999] * 3
    # what the world states say was applied: nothing (the state was put back), never learned
    assert [s.applied_status for s in client.states[-3:]] == [WorldState.APPLIED_RESTORED] * 3
    assert sim.wait_for_output("gave an implausible state: 'actuator' position.x must be in")
    assert sim.output().count("gave an implausible state") == 1, sim.output()  # once per run

    assert client.call(Trigger, "reset", Trigger.Request()).success
    assert client.spin_until(lambda: client.states[-1].run == 1)
    blue = model(client.states[-1], "blue").pose
    assert (blue.position.x, blue.position.y, blue.position.z) == (0.0, 0.25, 0.05)
    assert (blue.orientation.x, blue.orientation.y, blue.orientation.z,
            blue.orientation.w) == (0.0, 0.0, 0.0, 1.0)
    push(150)
    with World(load_scenario("thesis")) as fresh:
        for _ in range(150):
            fresh.step(0.0, 0.5)
        expected = fresh.snapshot()
    last = client.states[-1]
    for i, spec in enumerate(expected.objects):
        p, q = model(last, spec.name).pose.position, model(last, spec.name).pose.orientation
        assert [p.x, p.y, p.z, q.x, q.y, q.z, q.w] == expected.state[i, :7].tolist()
    assert all(all_finite(s) for s in client.states)
    stop_cleanly(sim)


ACTUATOR_LINE = ("  - {name: actuator, id: 0, shape: sphere, size: [0.025], mass: 10, "
                 "friction: 0.01,\n     start: {x: 0, y: 0}}\n")


def scenario_text(blue="size: [0.5, 0.1, 0.1], mass: 1, start: {x: 0, y: 0.25}", extra="",
                  top=""):
    """A scenario file: the actuator and a blue box with the given fields."""
    return (f"{top}objects:\n{ACTUATOR_LINE}"
            f"  - {{name: blue, id: 1, shape: box, friction: 0.9, {blue}}}\n{extra}")


BAD_SCENARIOS = {
    "bad": scenario_text("size: [-0.5, 0.1, 0.1], mass: 1, start: {x: 0, y: 0.25}"),
    "far": scenario_text("size: [0.5, 0.1, 0.1], mass: 1, start: {x: 1.0e+300, y: 0.25}"),
    "heavy": scenario_text("size: [0.5, 0.1, 0.1], mass: 1.0e+300, start: {x: 0, y: 0.25}"),
    "gravity": scenario_text(top="gravity: 1.0e+300\n"),
    "big_id": scenario_text(extra="  - {name: red, id: 5000000000, shape: box, size: [0.3, 0.3, "
                                  "0.1], mass: 1, friction: 0.9, start: {x: -0.6, y: 0.35}}\n"),
    "twins": scenario_text(extra="  - {name: red, id: 2, shape: box, size: [0.5, 0.1, 0.1], "
                                 "mass: 1, friction: 0.9, start: {x: 0, y: 0.25}}\n"),
}



def test_a_matched_silent_controller_is_waited_for_and_named(start_process, client):
    """Lock-step never steps past a frame while a node that publishes actuator_command is
    matched (a stopped or idle controller), however long command_timeout is exceeded."""
    sim = start_sim(start_process, "command_timeout:=0.2")
    client.follow_states()  # has an actuator_command publisher, never answers
    assert sim.wait_for_output("are matched but silent", 20), sim.output()
    line = next(x for x in sim.output().splitlines() if "matched but silent" in x)
    assert "frame 0 of run 0 has waited" in line and "/sim_test_client" in line, line
    client.spin_for(1.0)
    assert {s.frame for s in client.states} == {0}
    assert "stepping with zero velocity" not in sim.output()
    client.command(0)  # the controller answers after all: the world goes on
    assert client.spin_until(lambda: client.states[-1].frame == 1)
    assert client.states[-1].applied_status == WorldState.APPLIED_ANSWERED
    stop_cleanly(sim)


@pytest.mark.parametrize("params, message", [
    (["scenario:={bad}"], "bad.yaml: objects[1].size[0] must be in [0.001, 10] m, got -0.5"),
    (["scenario:={far}"], "far.yaml: objects[1].start.x must be in [-10, 10] m, got 1e+300"),
    (["scenario:={heavy}"], "heavy.yaml: objects[1].mass must be in [0.001, 1000] kg, got 1e+300"),
    (["scenario:={gravity}"], "gravity.yaml: gravity must be in [-100, 0] m/s^2, got 1e+300"),
    (["scenario:={big_id}"],
     "big_id.yaml: objects[2].id must be an integer in [0, 4294967295], got 5000000000"),
    (["scenario:={twins}"], "twins.yaml: objects[2].start puts 'red' 0.1 m into 'blue' "
                            "(objects[1]); objects must not overlap at their start poses"),
    (["scenario:=no_such_world"], "no_such_world: no such scenario file"),
    (["mode:=fast"], "parameter mode must be one of lockstep, realtime"),
    (["steps_per_frame:=0"], "steps_per_frame must be an integer in [1, 1000], got 0"),
    (["steps_per_frame:=100000000"],
     "steps_per_frame must be an integer in [1, 1000], got 100000000"),
    (["physics_step:=1.0e+300"], "physics_step must be in [1e-05, 0.1] s, got 1e+300"),
    (["max_speed:=999.0"], "max_speed must be in (0, 10] m/s, got 999"),
    (["command_timeout:=1.0e+300"],
     "parameter command_timeout must be in [0, 3600] s, got 1e+300"),
])
def test_bad_configuration_refuses_to_start(start_process, tmp_path, params, message):
    files = {}
    for name, text in BAD_SCENARIOS.items():
        files[name] = tmp_path / f"{name}.yaml"
        files[name].write_text(text)
    args = [installed_executable("pushlearn_sim", "sim_node"), "--ros-args"]
    for param in params:
        args += ["-p", param.format(**files)]
    sim = start_process(args, name="sim_node")
    assert sim.proc.wait(timeout=30) == 1
    output = sim.output()
    assert message in output and "Traceback" not in output, output
    assert output.count("cannot start:") == 1, output


def test_sigterm_while_free_running_exits_cleanly(start_process, client):
    sim = start_sim(start_process, "mode:=realtime", "real_time_factor:=0.0")
    client.follow_states()
    assert client.spin_until(lambda: len(client.states) >= 50)  # stepping back to back
    sim.proc.terminate()
    assert sim.proc.wait(timeout=20) == 0, sim.output()
    assert "Traceback" not in sim.output() and "Error" not in sim.output(), sim.output()
