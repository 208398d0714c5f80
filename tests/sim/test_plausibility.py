"""The plausibility bounds shared by simulator and models (pushlearn_common.plausibility):
every checker with known inputs and outputs."""

import math
import re

import numpy as np
import pytest
from pushlearn_common.plausibility import (
    MAX_SPEED,
    OBJECT_ID,
    WORKSPACE_XY,
    WORKSPACE_Z,
    Footprint,
    PlausibilityError,
    Range,
    check_integer,
    check_motion,
    check_number,
    check_position,
    footprint_overlap,
    footprints_overlap,
    motion_within_bounds,
    normalised_quaternion,
    state_problem,
)

REST = (0.0, 0.25, 0.05, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def refused(message, function, *args, **kwargs):
    with pytest.raises(PlausibilityError, match=re.escape(message)):
        function(*args, **kwargs)


def test_ranges_hold_their_ends_and_print_with_their_unit():
    assert -10.0 in WORKSPACE_XY and 10.0 in WORKSPACE_XY and 10.000001 not in WORKSPACE_XY
    assert math.nan not in WORKSPACE_XY and math.inf not in WORKSPACE_XY
    assert 0.0 not in MAX_SPEED and 10.0 in MAX_SPEED  # open at 0
    assert str(WORKSPACE_XY) == "[-10, 10] m" and str(MAX_SPEED) == "(0, 10] m/s"
    assert str(OBJECT_ID) == "[0, 4294967295]" and str(Range(0.5, 2.5)) == "[0.5, 2.5]"
    assert isinstance(PlausibilityError("x"), ValueError)


def test_check_number_accepts_reals_within_the_bound_only():
    assert check_number(3, "x", WORKSPACE_XY) == 3.0
    assert check_number(np.float32(-2.5), "x", WORKSPACE_XY) == -2.5
    refused("x must be in [-10, 10] m, got 1e+06", check_number, 1e6, "x", WORKSPACE_XY)
    refused("x must be in [-10, 10] m, got nan", check_number, math.nan, "x", WORKSPACE_XY)
    refused("x must be in [-10, 10] m, got -inf", check_number, -math.inf, "x", WORKSPACE_XY)
    refused("x must be a number in [-10, 10] m, got True", check_number, True, "x",
            WORKSPACE_XY)
    refused("x must be a number in [-10, 10] m, got 'left'", check_number, "left", "x",
            WORKSPACE_XY)


def test_check_integer_accepts_integers_within_the_bound_only():
    assert check_integer(np.int64(7), "id", OBJECT_ID) == 7
    assert check_integer(2**32 - 1, "id", OBJECT_ID) == 4294967295
    for value in (2**32, -1, 5_000_000_000, 1.0, True, "1"):
        refused(f"id must be an integer in [0, 4294967295], got {value!r}", check_integer,
                value, "id", OBJECT_ID)


def test_check_position_names_the_axis():
    assert check_position(1, -2, 0.05) == (1.0, -2.0, 0.05)
    refused("pose.y must be in [-10, 10] m, got 1e+300", check_position, 0, 1e300, 0, "pose")
    refused("position.z must be in [-1, 10] m, got -1.5", check_position, 0, 0, -1.5)
    assert WORKSPACE_Z.low == -1.0


@pytest.mark.parametrize("quaternion, expected", [
    ((1e200, 1e200, 1e200, 1e200), (0.5, 0.5, 0.5, 0.5)),  # the plain norm overflows
    ((-1.7e308, 1.7e308, -1.7e308, 1.7e308), (-0.5, 0.5, -0.5, 0.5)),
    ((1e-300, 0.0, 0.0, 1e-300), (math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5))),  # it vanishes
    ((5e-324, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)),  # the smallest denormal
    ((0.0, 0.0, 2.0, 2.0), (0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5))),
    ((0, 0, 0, 3), (0.0, 0.0, 0.0, 1.0)),
])
def test_quaternions_are_normalised_without_overflow(quaternion, expected):
    unit = normalised_quaternion(*quaternion)
    assert unit == pytest.approx(expected, rel=1e-15, abs=0.0)
    assert math.fsum(c * c for c in unit) == pytest.approx(1.0, rel=1e-15)


def test_ordinary_quaternions_give_the_bits_of_the_plain_norm():
    rng = np.random.default_rng(13)
    for x, y, z, w in rng.normal(size=(200, 4)).tolist():
        norm = math.sqrt(x * x + y * y + z * z + w * w)
        assert normalised_quaternion(x, y, z, w) == (x / norm, y / norm, z / norm, w / norm)


@pytest.mark.parametrize("quaternion, message", [
    ((0.0, 0.0, 0.0, 0.0), "orientation (0, 0, 0, 0) is a zero quaternion, not a rotation"),
    ((0.0, 0.0, math.nan, 1.0), "orientation must be 4 finite numbers (x, y, z, w), got "
                                "(0, 0, nan, 1)"),
    ((math.inf, 0.0, math.nan, 1.0), "must be 4 finite numbers"),
    ((0.0, -math.inf, 0.0, 1.0), "must be 4 finite numbers"),
    ((0.0, 0.0, "z", 1.0), "orientation must be 4 numbers (x, y, z, w), got (0.0, 0.0, 'z'"),
])
def test_quaternions_that_are_no_rotation_are_refused(quaternion, message):
    refused(message, normalised_quaternion, *quaternion)


def test_motion_bounds_agree_with_their_reasons():
    assert motion_within_bounds(10.0, -10.0, 100.0, -100.0, 1000.0)
    for bad in ((10.5, 0, 0, 0, 0), (0, math.nan, 0, 0, 0), (0, 0, 101, 0, 0),
                (0, 0, 0, -math.inf, 0), (0, 0, 0, 0, 1001)):
        assert not motion_within_bounds(*bad)
        with pytest.raises(PlausibilityError):
            check_motion(*bad)
    refused("'blue' lin_vel.y must be in [-100, 100] m/s, got -inf", check_motion,
            0, 0, 0, -math.inf, 0, prefix="'blue' ")
    refused("ang_vel.z must be in [-1000, 1000] rad/s, got 1001", check_motion, 0, 0, 0, 0, 1001)
    check_motion(10.0, -10.0, 100.0, -100.0, 1000.0)  # no exception


def _with(index, value):
    row = list(REST)
    row[index] = value
    return tuple(row)


@pytest.mark.parametrize("row, problem", [
    (REST, None),
    (_with(0, math.nan), "'blue' position.x must be in [-10, 10] m, got nan"),
    (_with(2, -15.6), "'blue' position.z must be in [-1, 10] m, got -15.6"),  # sinking
    (_with(7, 150.0), "'blue' lin_vel.x must be in [-100, 100] m/s, got 150"),
    (_with(12, -1e4), "'blue' ang_vel.z must be in [-1000, 1000] rad/s, got -10000"),
    (_with(5, 1e200), "'blue' orientation.z must be in [-1.001, 1.001], got 1e+200"),
    (_with(6, 0.0), "'blue' orientation (0, 0, 0, 0) must be a unit quaternion (squared norm "
                    "in [0.998, 1.002]), got 0"),
    (_with(5, 0.1), "'blue' orientation (0, 0, 0.1, 1) must be a unit quaternion (squared "
                    "norm in [0.998, 1.002]), got 1.01"),
])
def test_state_problem_names_the_first_implausible_value(row, problem):
    assert state_problem("blue", row) == problem


def test_footprint_overlaps_of_circles_and_rectangles():
    ball, box = Footprint(0.0, 0.0, radius=0.025), Footprint(0.0, 0.25, half_x=0.25, half_y=0.05)
    assert footprint_overlap(ball, box) == pytest.approx(-0.175)  # the thesis start: apart
    assert footprint_overlap(Footprint(0.0, 0.19, radius=0.025), box) == pytest.approx(0.015)
    assert footprint_overlap(box, Footprint(0.1, 0.25, radius=0.025)) == pytest.approx(0.075)
    corner = Footprint(0.27, 0.32, radius=0.03)  # 0.02 m from the corner in x and y
    assert footprint_overlap(corner, box) == pytest.approx(0.03 - math.hypot(0.02, 0.02))
    assert footprint_overlap(Footprint(0, 0, radius=1), Footprint(1.5, 0, radius=1)) == \
        pytest.approx(0.5)
    assert footprint_overlap(box, box) == pytest.approx(0.1)
    beside = Footprint(0.5, 0.25, half_x=0.25, half_y=0.05)
    assert footprint_overlap(box, beside) == pytest.approx(0.0, abs=1e-12)
    assert not footprints_overlap(box, beside)  # touching faces
    turned = Footprint(0.28, 0.4, math.pi / 2, half_x=0.25, half_y=0.05)
    assert footprint_overlap(box, turned) == pytest.approx(0.02)
    assert footprint_overlap(box, Footprint(0.28, 0.4, half_x=0.25, half_y=0.05)) == \
        pytest.approx(-0.05)
    assert footprints_overlap(box, turned)

