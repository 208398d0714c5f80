"""Bad actuator commands and goals (issue 6, "Bad input").

Actuator velocities that are NaN, infinite or huge are rejected (zero velocity) or capped at
``max_speed`` (thesis §4.1.2: 0.5 m/s) by the physics core; unknown ``cmd`` values stop the
actuator in sim_node. Whatever arrives, the simulator keeps running and no NaN reaches the
world. Move-to-target goals with an unknown object, a non-finite target or tolerance, a
tolerance <= 0 or max_frames <= 0 are refused with a reason."""

import math
import time

import numpy as np
import pytest
from conftest import installed_executable
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pushlearn_common.plausibility import WORKSPACE_HALF_WIDTH
from pushlearn_models.action_source import validate_goal
from pushlearn_models.core.state import Target
from pushlearn_models.evaluation.inprocess import make_world, world_state
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from pushlearn_msgs.msg import ActuatorCommand

pytest_plugins = ("node_fixtures",)

MAX_SPEED = 0.5
any_float = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                      st.sampled_from([1e308, -1e308, 1e9, 5e-324]))


def all_finite(snapshot) -> bool:
    return all(np.isfinite(a).all() for a in (snapshot.positions, snapshot.orientations,
                                               snapshot.linear_velocities,
                                               snapshot.angular_velocities))


@settings(max_examples=25, deadline=None)
@given(commands=st.lists(st.tuples(any_float, any_float), min_size=1, max_size=12))
def test_any_velocity_leaves_the_world_finite_and_the_actuator_within_max_speed(commands):
    world = make_world("thesis")
    try:
        for vx, vy in commands:
            world.step(vx, vy)
            applied = world.velocity
            assert math.hypot(*applied) <= MAX_SPEED * (1 + 1e-12)
            if not (math.isfinite(vx) and math.isfinite(vy)):
                assert applied == (0.0, 0.0)
            assert all_finite(world.snapshot())
        actuator = world_state(world).get("actuator")
        assert math.hypot(actuator.x, actuator.y) <= MAX_SPEED * 0.01 * len(commands) + 1e-6
    finally:
        world.close()


def test_any_command_over_dds_keeps_the_simulator_running_and_the_world_finite(client,
                                                                               start_process):
    sim = start_process([installed_executable("pushlearn_sim", "sim_node"), "--ros-args",
                         "-p", "command_timeout:=0.0"], name="sim")
    assert sim.wait_for_output("scenario", 30), sim.output()
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                     reliability=ReliabilityPolicy.RELIABLE)
    publisher = client.node.create_publisher(ActuatorCommand, "actuator_command", qos)
    client.wait(lambda: client.worlds and publisher.get_subscription_count() > 0, 30,
                "the simulator's first world state")
    commands = []

    @settings(max_examples=20, deadline=None, database=None,
              suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(cmd=st.integers(0, 255), vx=any_float, vy=any_float)
    def collect(cmd, vx, vy):
        commands.append((cmd, vx, vy))

    collect()
    for cmd, vx, vy in commands:
        frame = client.worlds[-1].frame
        msg = ActuatorCommand(cmd=cmd, frame=frame)
        msg.direction.x, msg.direction.y = vx, vy
        deadline = time.monotonic() + 10
        while client.worlds[-1].frame == frame:  # sent again until the frame is answered
            assert time.monotonic() < deadline and sim.proc.poll() is None, sim.output()
            publisher.publish(msg)
            time.sleep(0.05)
    assert sim.proc.poll() is None
    assert client.worlds[-1].frame >= len(commands)
    for state in client.worlds:
        for model in state.models:
            values = (model.pose.position.x, model.pose.position.y, model.pose.position.z,
                      model.pose.orientation.z, model.pose.orientation.w, model.lin_vel.x,
                      model.lin_vel.y, model.ang_vel.z)
            assert all(math.isfinite(v) for v in values), (state.frame, model)
    actuator = [m for m in client.worlds[-1].models if m.name == "actuator"][0]
    assert math.hypot(actuator.lin_vel.x, actuator.lin_vel.y) <= MAX_SPEED + 1e-6
    assert "Traceback" not in sim.output()


goal_values = st.floats(allow_nan=True, allow_infinity=True)


@pytest.fixture(scope="module")
def thesis_state():
    world = make_world("thesis")
    try:
        return world_state(world)
    finally:
        world.close()


@settings(max_examples=300, deadline=None)
@given(obj=st.sampled_from(["blue", "actuator", "green", ""]), x=goal_values, y=goal_values,
       yaw=goal_values, tolerance=goal_values, max_frames=st.integers(-10, 10))
def test_bad_goals_always_have_a_reason_and_good_ones_none(thesis_state, obj, x, y, yaw,
                                                           tolerance, max_frames):
    state = thesis_state
    reason = validate_goal(Target(obj, x, y, yaw), tolerance, max_frames, state)
    bad = (not all(math.isfinite(v) for v in (x, y, yaw, tolerance)) or tolerance <= 0
           or max(abs(x), abs(y)) > WORKSPACE_HALF_WIDTH
           or max_frames <= 0 or obj not in state)
    assert bool(reason) == bad, (reason, obj, x, y, yaw, tolerance, max_frames)
    assert validate_goal(Target("blue", 0.1, 0.5, 0.0), 0.01, 10, None) == \
        "no world state received yet"
