"""Non-penetration of two boxes (``core.overlap``): known overlapping footprints, known
separated poses."""

import math

import pytest
from pushlearn_models.core.overlap import box_overlap, separated

SQUARE = (0.2, 0.2)  # full extents (m)
TOUCH = 1e-12  # what is left of an overlap after separating: rounding only


def test_disjoint_boxes_do_not_overlap():
    assert box_overlap((0.0, 0.0, 0.0), SQUARE, (0.25, 0.0, 0.0), SQUARE) is None
    assert separated((0.0, 0.0, 0.0), SQUARE, (0.25, 0.0, 0.0), SQUARE, 1.0) is None
    # a diamond whose corner stops short of the square's edge (0.1 + 0.1 * sqrt 2 = 0.2414)
    assert box_overlap((0.0, 0.0, 0.0), SQUARE, (0.245, 0.0, math.pi / 4), SQUARE) is None


def test_aligned_boxes_overlap_by_their_depth_along_the_centre_line():
    depth, axis = box_overlap((0.0, 0.0, 0.0), SQUARE, (0.15, 0.02, 0.0), SQUARE)
    assert depth == pytest.approx(0.05, abs=1e-12)
    assert axis == pytest.approx((1.0, 0.0), abs=1e-12)
    depth, axis = box_overlap((0.0, 0.0, 0.0), SQUARE, (0.01, -0.17, 0.0), SQUARE)
    assert depth == pytest.approx(0.03, abs=1e-12)
    assert axis == pytest.approx((0.0, -1.0), abs=1e-12)


@pytest.mark.parametrize("share", [1.0, 0.5, 0.0])
def test_turned_boxes_separate_along_their_own_axis_and_share_the_depth(share):
    a, b = separated((0.0, 0.0, 0.3), SQUARE, (0.15, 0.0, 0.3), SQUARE, share)
    # both turned by 0.3 rad: the centre line is not the separating axis, the box's x is
    c, s = math.cos(0.3), math.sin(0.3)
    along = 0.15 * c  # the overlap along the boxes' x axis (cos 0.3, sin 0.3)
    depth = 0.2 - along
    assert a == pytest.approx((-(1 - share) * depth * c, -(1 - share) * depth * s, 0.3),
                              abs=1e-12)
    assert b == pytest.approx((0.15 + share * depth * c, share * depth * s, 0.3), abs=1e-12)
    left = box_overlap(a, SQUARE, b, SQUARE)
    assert left is None or left[0] < TOUCH


def test_separated_aligned_boxes_move_by_the_known_amounts():
    for share, a_x, b_x in ((1.0, 0.0, 0.2), (0.5, -0.025, 0.175), (0.0, -0.05, 0.15)):
        a, b = separated((0.0, 0.0, 0.0), SQUARE, (0.15, 0.0, 0.0), SQUARE, share)
        assert a == pytest.approx((a_x, 0.0, 0.0), abs=1e-12)
        assert b == pytest.approx((b_x, 0.0, 0.0), abs=1e-12)


def test_a_diamond_is_pushed_until_its_corner_touches_the_edge():
    """A square turned by 45 degrees with its corner 0.0414 m inside the other's edge: the
    shallowest axis is the upright square's x axis, and the diamond leaves along it."""
    a, b = separated((0.0, 0.0, 0.0), SQUARE, (0.2, 0.0, math.pi / 4), SQUARE, 1.0)
    assert a == (0.0, 0.0, 0.0)
    assert b == pytest.approx((0.1 + 0.1 * math.sqrt(2.0), 0.0, math.pi / 4), abs=1e-12)
    left = box_overlap(a, SQUARE, b, SQUARE)
    assert left is None or left[0] < TOUCH


def test_unequal_boxes_separate_along_the_shallow_axis():
    """A long thin box (0.5 x 0.1) lying 0.02 m into a square from above: out along +y."""
    a, b = separated((0.0, 0.0, 0.0), SQUARE, (0.05, 0.13, 0.0), (0.5, 0.1), 0.5)
    assert a == pytest.approx((0.0, -0.01, 0.0), abs=1e-12)
    assert b == pytest.approx((0.05, 0.14, 0.0), abs=1e-12)


def test_an_overlap_within_the_tolerance_counts_as_touching():
    a, b = (0.0, 0.0, 0.0), (0.2 - 1e-10, 0.0, 0.0)
    assert box_overlap(a, SQUARE, b, SQUARE)[0] == pytest.approx(1e-10, abs=1e-15)
    assert separated(a, SQUARE, b, SQUARE, 1.0, tolerance=1e-9) is None
    assert separated(a, SQUARE, b, SQUARE, 1.0)[1][0] == pytest.approx(0.2, abs=1e-15)
