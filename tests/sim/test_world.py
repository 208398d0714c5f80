"""The PyBullet world: thesis calibration (§5.2.1), determinism, reset identity, command
sanitising (§4.1.2) and bad input."""

import math
import re

import numpy as np
import pybullet
import pytest
from pushlearn_common.plausibility import PlausibilityError
from pushlearn_sim.physics import CommandStatus, PoseError, World, load_scenario

THESIS = load_scenario("thesis")
PUSH = (0.0, 0.5)  # the Push Task's action primitive: 0.5 m/s straight ahead (§5.2.1)
FRAMES = 150  # one Push Task run


@pytest.fixture
def world():
    with World(THESIS) as w:
        yield w


def push_run(world, offset, frames=FRAMES):
    """One Push Task run from actuator start x = offset: (last snapshot, first contact frame)."""
    world.reset()
    world.set_pose("actuator", offset, 0.0)
    first_contact = None
    for _ in range(frames):
        world.step(*PUSH)
        snapshot = world.snapshot()
        if first_contact is None and snapshot.contacts:
            first_contact = snapshot.frame
    return snapshot, first_contact


def test_centre_push_moves_the_block_0_575_m_and_contact_starts_at_frame_36(world):
    snapshot, first_contact = push_run(world, 0.0)
    x, y, z = snapshot.positions[snapshot.index("blue")]
    # actuator travels 0.75 m and touches the block's face at y = 0.175 after 0.175 m
    assert y - 0.25 == pytest.approx(0.575, abs=0.005)
    assert abs(x) < 0.005 and abs(snapshot.yaw("blue")) < 0.01
    assert z == pytest.approx(0.05, abs=1e-3)
    assert first_contact == 36  # thesis: "about 35 update steps"


def test_peak_rotation_near_1_04_rad_at_offsets_around_plus_minus_0_105(world):
    offsets = np.round(np.arange(0.06, 0.1501, 0.015), 3)
    yaws = [push_run(world, off)[0].yaw("blue") for off in offsets]
    peak = int(np.argmax(yaws))
    assert 0.09 <= offsets[peak] <= 0.12
    assert 0.98 <= yaws[peak] <= 1.08  # thesis: 1.02 rad at 0.105 m
    mirrored = push_run(world, -offsets[peak])[0].yaw("blue")
    assert mirrored == pytest.approx(-yaws[peak], abs=0.02)  # pushing left turns it clockwise
    assert all(0.2 < yaw <= yaws[peak] for yaw in yaws)


@pytest.mark.parametrize("offset", [0.28, -0.28, 0.4])
def test_offsets_beyond_0_275_miss_the_block(world, offset):
    snapshot, first_contact = push_run(world, offset)
    assert first_contact is None
    x, y, _ = snapshot.positions[snapshot.index("blue")]
    assert abs(x) < 1e-3 and abs(y - 0.25) < 1e-3 and abs(snapshot.yaw("blue")) < 1e-3


def test_the_kinematic_actuator_follows_the_command_exactly_even_while_pushing(world):
    for frame in range(1, 101):
        world.step(*PUSH)
        position = world.snapshot().positions[0]
        assert position == pytest.approx([0.0, 0.5 * 0.01 * frame, 0.025], abs=1e-9)
    snapshot = world.snapshot()
    assert snapshot.orientations[0].tolist() == [0.0, 0.0, 0.0, 1.0]
    assert snapshot.linear_velocities[0] == pytest.approx([0.0, 0.5, 0.0])


def test_contacts_carry_names_normal_and_force(world):
    for _ in range(40):
        world.step(*PUSH)
    (contact,) = world.snapshot().contacts  # ground contacts are not reported
    assert (contact.object_a, contact.object_b) == ("actuator", "blue")
    assert contact.normal == pytest.approx((0.0, -1.0, 0.0), abs=0.03)  # blue -> actuator
    assert contact.position[1] == pytest.approx(0.2, abs=0.05)
    assert contact.normal_force > 0 and contact.distance < 1e-3


def _drive(world, frames=120):
    """A fixed command sequence that pushes, turns and backs off; the stacked states."""
    states = []
    for k in range(frames):
        angle = 0.03 * k
        world.step(0.5 * math.sin(angle), 0.5 * math.cos(angle))
        states.append(world.snapshot().state)
    return np.stack(states)


def test_same_commands_give_bit_identical_states():
    with World(THESIS) as a, World(THESIS) as b:  # two worlds coexist in one process
        assert np.array_equal(_drive(a), _drive(b))


def test_reset_is_bit_identical_to_a_fresh_world():
    with World(THESIS) as used, World(THESIS) as fresh:
        _drive(used, 80)
        used.set_pose("blue", 0.2, 0.4, quaternion=(0, 0, 0.3, 1))
        used.reset()
        assert (used.frame, used.run) == (0, 1)
        assert np.array_equal(used.snapshot().state, fresh.snapshot().state)
        assert np.array_equal(_drive(used), _drive(fresh))


def test_time_is_monotonic_across_resets(world):
    for _ in range(5):
        world.step(*PUSH)
    assert world.time == pytest.approx(0.05)
    world.reset()
    assert world.frame == 0 and world.time == pytest.approx(0.05)
    world.step(*PUSH)
    assert world.snapshot().time == pytest.approx(0.06)


@pytest.mark.parametrize("command, expected", [
    ((3.0, 4.0), (0.3, 0.4)),
    ((0.0, -2.0), (0.0, -0.5)),
    ((0.3, 0.4), (0.3, 0.4)),
])
def test_speed_is_capped_at_max_speed(world, command, expected):
    status = world.step(*command)
    assert status is (CommandStatus.CAPPED if math.hypot(*command) > 0.5 else
                      CommandStatus.ACCEPTED)
    assert world.velocity == pytest.approx(expected)
    assert world.snapshot().positions[0][:2] == pytest.approx(np.multiply(expected, 0.01))


@pytest.mark.parametrize("command, expected", [
    ((0.0, 999.0), (0.0, 0.5)),
    ((-7.0, 0.0), (-0.5, 0.0)),
    ((0.0, -1e300), (0.0, -0.5)),
])
def test_axis_aligned_commands_are_capped_to_exactly_max_speed(world, command, expected):
    assert world.sanitise_velocity(*command) == (expected, CommandStatus.CAPPED)


@pytest.mark.parametrize("command", [(math.nan, 0.1), (0.1, math.inf), (-math.inf, 0.0),
                                     ("fast", 0.0), (None, 0.2)])
def test_non_finite_or_non_numeric_commands_stop_the_actuator(world, command):
    world.step(*PUSH)
    assert world.step(*command) is CommandStatus.REJECTED
    assert world.velocity == (0.0, 0.0)
    assert world.snapshot().positions[0] == pytest.approx([0.0, 0.005, 0.025])


def test_set_pose_normalises_quaternions_and_zeroes_velocities(world):
    world.step(*PUSH)
    applied = world.set_pose("blue", 0.3, 0.6, quaternion=(0.0, 0.0, 2.0, 2.0))
    assert applied == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)))
    snapshot = world.snapshot()
    i = snapshot.index("blue")
    assert snapshot.positions[i] == pytest.approx([0.3, 0.6, 0.05])
    assert snapshot.yaw("blue") == pytest.approx(math.pi / 2)
    assert not snapshot.linear_velocities[i].any()


def test_the_actuator_keeps_orientation_zero(world):
    applied = world.set_pose("actuator", 0.1, -0.1, quaternion=(0.0, 0.0, 1.0, 0.0))
    assert applied == (0.0, 0.0, 0.0, 1.0)
    assert world.snapshot().orientations[0].tolist() == [0.0, 0.0, 0.0, 1.0]


@pytest.mark.parametrize("kwargs, message", [
    ({"name": "green", "x": 0, "y": 0}, "unknown object 'green'; known objects: actuator, blue"),
    ({"name": "blue", "x": 0, "y": 0, "quaternion": (0, 0, 0, 0)}, "zero quaternion"),
    ({"name": "blue", "x": math.nan, "y": 0},
     "pose of 'blue': position.x must be in [-10, 10] m, got nan"),
    ({"name": "blue", "x": 1e6, "y": 0},
     "pose of 'blue': position.x must be in [-10, 10] m, got 1e+06"),
    ({"name": "actuator", "x": 0, "y": -10.01}, "position.y must be in [-10, 10] m, got -10.01"),
    ({"name": "blue", "x": 0, "y": 0, "z": 1e300}, "position.z must be in [-1, 10] m"),
    ({"name": "blue", "x": 0, "y": 0, "quaternion": (0, 0, math.inf, 1)}, "4 finite numbers"),
    ({"name": "blue", "x": 0, "y": 0, "quaternion": (0, 1)}, "must be 4 numbers"),
    ({"name": "blue", "x": 0, "y": 0, "quaternion": 5}, "must be 4 numbers"),
    ({"name": "blue", "x": "left", "y": 0}, "position.x must be a number"),
])
def test_bad_poses_are_refused_and_leave_the_world_unchanged(world, kwargs, message):
    before = world.snapshot().state
    with pytest.raises(PoseError, match=re.escape(message)):
        world.set_pose(**kwargs)
    assert np.array_equal(world.snapshot().state, before)


@pytest.mark.parametrize("kwargs, message", [
    ({"physics_step": 0.0}, "physics_step must be in [1e-05, 0.1] s, got 0"),
    ({"physics_step": math.nan}, "physics_step must be in [1e-05, 0.1] s, got nan"),
    ({"physics_step": 1e300}, "physics_step must be in [1e-05, 0.1] s, got 1e+300"),
    ({"steps_per_frame": 0}, "steps_per_frame must be an integer in [1, 1000], got 0"),
    ({"steps_per_frame": 2.5}, "steps_per_frame must be an integer in [1, 1000], got 2.5"),
    ({"steps_per_frame": 100_000_000}, "steps_per_frame must be an integer in [1, 1000]"),
    ({"max_speed": -1.0}, "max_speed must be in (0, 10] m/s, got -1"),
    ({"max_speed": 999.0}, "max_speed must be in (0, 10] m/s, got 999"),
    ({"solver_iterations": 10**6}, "solver_iterations must be an integer in [1, 1000]"),
    ({"command_jitter_steps": 11},
     "command_jitter_steps (at most steps_per_frame) must be an integer in [0, 10], got 11"),
    ({"seed": -3}, "seed must be an integer in [0, 9223372036854775807], got -3"),
])
def test_bad_world_settings_are_clear_errors(kwargs, message):
    with pytest.raises(PlausibilityError, match=re.escape(message)):
        World(THESIS, **kwargs)


def test_physics_step_and_steps_per_frame_set_the_frame_period():
    with World(THESIS, physics_step=0.002, steps_per_frame=5) as world:
        world.step(*PUSH)
        assert world.frame_period == pytest.approx(0.01) and world.time == pytest.approx(0.01)
        assert world.snapshot().positions[0][1] == pytest.approx(0.005)


def test_command_jitter_delays_new_commands_reproducibly_per_seed():
    def first_frame_travel(seed):
        with World(THESIS, command_jitter_steps=10, seed=seed) as world:
            travels = []
            for _ in range(6):
                world.reset()
                world.step(*PUSH)
                travels.append(world.snapshot().positions[0][1])
            return travels

    travels = first_frame_travel(1)
    assert travels == first_frame_travel(1)
    assert travels != first_frame_travel(2)
    # a command delayed by d of 10 physics steps moves the actuator 0.5 m/s * (10 - d) ms
    steps = [round(t / 0.0005) for t in travels]
    assert all(0 <= s <= 10 for s in steps) and len(set(steps)) > 1
    assert travels == pytest.approx([0.0005 * s for s in steps], abs=1e-9)


def test_many_objects_world_reports_contacts_between_objects():
    with World(load_scenario("many_objects")) as world:
        world.set_pose("actuator", 0.15, 0.0)  # behind cube_04 of the first row
        touching = set()
        for _ in range(150):
            world.step(*PUSH)
            touching |= {(c.object_a, c.object_b) for c in world.snapshot().contacts}
        snapshot = world.snapshot()
        assert snapshot.state.shape == (25, 13)
        assert ("actuator", "cube_04") in touching
        assert {"cube_04", "cube_10"} in [set(pair) for pair in touching]  # pushed onto row 2
        assert snapshot.positions[snapshot.index("cube_01")] == pytest.approx(
            [-0.75, 0.25, 0.05], abs=1e-3)


# ---------------------------------------------------------------- plausibility (issue 13)
def test_a_quaternion_whose_norm_overflows_is_normalised_and_the_world_stays_finite(world):
    # the plain norm of (1e200, ...) is inf: normalised by it, the pose was (0, 0, 0, 0) and
    # every later state NaN
    assert world.set_pose("blue", 0.0, 0.25, quaternion=(1e200,) * 4) == (0.5, 0.5, 0.5, 0.5)
    assert world.snapshot().orientations[1].tolist() == [0.5, 0.5, 0.5, 0.5]
    for _ in range(60):
        world.step(*PUSH)
        assert np.isfinite(world.snapshot().state).all()
    assert world.restores == 0 and world.last_restore is None


def inject_zero_quaternion(world):
    """A pose no World method accepts, put straight into the engine: the next step is NaN."""
    pybullet.resetBasePositionAndOrientation(world.body_id("blue"), (0.0, 0.25, 0.05),
                                             (0.0, 0.0, 0.0, 0.0),
                                             physicsClientId=world.client_id)


def test_an_implausible_step_restores_the_last_plausible_state_and_reports_it(world):
    for _ in range(5):
        world.step(*PUSH)
    before = world.snapshot()
    inject_zero_quaternion(world)
    world.step(*PUSH)
    after = world.snapshot()
    assert world.restores == 1
    assert world.last_restore.startswith("the step to frame 6 (run 0) gave an implausible "
                                         "state: 'blue' position.x must be in [-10, 10] m, "
                                         "got nan; the last plausible state was restored")
    assert after.frame == 6 and np.array_equal(after.state, before.state)
    assert after.contacts == before.contacts
    for _ in range(100):  # the push goes on from the restored state
        world.step(*PUSH)
        assert np.isfinite(world.snapshot().state).all()
    assert world.restores == 1
    assert world.snapshot().positions[1][1] > 0.3  # the block is being pushed


@pytest.mark.parametrize("frames_after_the_bad_pose", [0, 1, 50])
def test_reset_after_an_implausible_world_is_bit_identical_to_a_fresh_world(
        frames_after_the_bad_pose):
    with World(THESIS) as used, World(THESIS) as fresh:
        _drive(used, 20)
        inject_zero_quaternion(used)
        for _ in range(frames_after_the_bad_pose):
            used.step(*PUSH)
        used.reset()
        assert np.array_equal(used.snapshot().state, fresh.snapshot().state)
        used_push, fresh_push = push_run(used, 0.0, 200), push_run(fresh, 0.0, 200)
        assert np.array_equal(used_push[0].state, fresh_push[0].state)
        assert used_push[1] == fresh_push[1] == 36
        assert used_push[0].positions[1][2] == pytest.approx(0.05, abs=1e-3)  # on the table
        assert np.array_equal(_drive(used), _drive(fresh))


def test_leaving_the_workspace_is_refused_by_restoring_the_last_plausible_state(world):
    world.set_pose("actuator", 9.999, 0.0)
    world.step(0.5, 0.0)  # to x = 10.004
    assert world.restores == 1 and "'actuator' position.x must be in [-10, 10] m, got 10.004" \
        in world.last_restore
    assert world.snapshot().positions[0].tolist() == [9.999, 0.0, 0.025]
    world.step(-0.5, 0.0)  # back into the workspace: moves as commanded
    assert world.snapshot().positions[0][0] == pytest.approx(9.994)
    assert world.restores == 1
    world.reset()
    assert world.snapshot().positions[0].tolist() == [0.0, 0.0, 0.025]
