"""Relative interaction features (thesis §4.3.1, Table 4.4, eq. 4.6, 4.7) against values
computed by hand."""

import math

import numpy as np
import pytest
from pushlearn_models.core.features import (
    CLOSING,
    DISTANCE,
    REL_VX,
    REL_VY,
    REL_X,
    REL_Y,
    apply_local_change,
    closest_distance,
    local_change,
    outline,
    relative_features,
    signed_distance,
    to_global,
    to_local,
    vector_to_global,
    vector_to_local,
)
from pushlearn_models.core.state import SHAPE_BOX, SHAPE_SPHERE, ObjectState


def blue(x=0.0, y=0.5, yaw=0.0):
    return ObjectState("blue", 15, SHAPE_BOX, (0.5, 0.1, 0.1), x, y, yaw)


def red(x=0.0, y=0.5, yaw=0.0):
    return ObjectState("red", 27, SHAPE_BOX, (0.3, 0.3, 0.1), x, y, yaw)


def actuator(x=0.0, y=0.0):
    return ObjectState("actuator", 8, SHAPE_SPHERE, (0.025, 0.025, 0.025), x, y)


def test_blue_block_above_actuator_moving_up():
    f = relative_features(blue(), actuator(), other_velocity=(0.0, 0.5))
    assert f[0] == 15 and f[1] == 8
    assert f[DISTANCE] == pytest.approx(0.425)        # 0.5 - 0.05 - 0.025
    assert f[CLOSING] == pytest.approx(-0.5)          # n = (0, -1)
    assert f[REL_X] == pytest.approx(0.0) and f[REL_Y] == pytest.approx(-0.5)
    assert f[REL_VX] == pytest.approx(0.0) and f[REL_VY] == pytest.approx(0.5)


def test_closing_weights_only_the_normal_component():
    f = relative_features(blue(), actuator(), other_velocity=(0.2, 0.1))
    assert f[CLOSING] == pytest.approx(-0.1)
    assert f[DISTANCE] == pytest.approx(0.425)


def test_red_block_distance():
    f = relative_features(red(), actuator(), other_velocity=(0.0, 0.5))
    assert f[DISTANCE] == pytest.approx(0.325)        # 0.5 - 0.15 - 0.025


def test_closing_uses_the_relative_velocity():
    # Block moving with the actuator: nothing closes.
    f = relative_features(blue(), actuator(), other_velocity=(0.0, 0.5),
                          ref_velocity=(0.0, 0.5))
    assert f[CLOSING] == pytest.approx(0.0)


def test_rotated_block_expresses_the_actuator_in_its_frame():
    # Block turned by 90°: its local x axis is the global y axis.
    f = relative_features(blue(yaw=math.pi / 2), actuator(), other_velocity=(0.0, 0.5))
    assert f[REL_X] == pytest.approx(-0.5) and f[REL_Y] == pytest.approx(0.0, abs=1e-12)
    assert f[REL_VX] == pytest.approx(0.5) and f[REL_VY] == pytest.approx(0.0, abs=1e-12)
    # The short end (half-length 0.25) now faces the actuator.
    assert f[DISTANCE] == pytest.approx(0.5 - 0.25 - 0.025)
    assert f[CLOSING] == pytest.approx(-0.5)


def test_corner_is_the_closest_point_diagonally():
    a = actuator(0.35, 0.35)                            # beyond the corner (0.25, 0.45)
    d, n = closest_distance(blue(), a)
    assert d == pytest.approx(math.hypot(0.1, 0.1) - 0.025)
    assert n == pytest.approx((math.sqrt(0.5), -math.sqrt(0.5)))


def test_box_against_box_uses_corners_of_both():
    d, n = closest_distance(blue(0.0, 0.0), red(0.0, 0.3))    # blue top y=0.05, red bottom 0.15
    assert d == pytest.approx(0.1)
    assert n == pytest.approx((0.0, 1.0))


def test_overlapping_boxes_have_a_positive_corner_edge_distance_but_a_negative_signed_one():
    # Blue's far edge (y = 0.055) 5 mm into red's near edge (y = 0.05): the corner-edge
    # distance is the 5 mm of the overlap, as a 5 mm gap would be; the signed distance is
    # minus the depth, its normal from blue towards red.
    overlapping, apart = red(0.0, 0.2), red(0.0, 0.21)
    assert closest_distance(blue(0.0, 0.005), overlapping)[0] == pytest.approx(0.005)
    assert closest_distance(blue(0.0, 0.005), apart)[0] == pytest.approx(0.005)
    d, n = signed_distance(blue(0.0, 0.005), overlapping)
    assert d == pytest.approx(-0.005) and n == pytest.approx((0.0, 1.0))
    assert signed_distance(blue(0.0, 0.005), apart) == closest_distance(blue(0.0, 0.005),
                                                                        apart)


def test_signed_distance_sees_a_crossing_without_a_corner_inside():
    # Blue (0.5 x 0.1) laid across red (0.3 x 0.3), turned by 90 degrees: no corner of
    # either lies inside the other, every corner-edge distance is positive, the outlines
    # overlap by the smaller extent along an axis (blue's 0.05 half-depth + red's 0.15).
    crossing = blue(0.0, 0.0, math.pi / 2)
    assert closest_distance(red(0.0, 0.0), crossing)[0] > 0.0
    d, _ = signed_distance(red(0.0, 0.0), crossing)
    assert d == pytest.approx(-0.2)
    # a turned box beside the other: apart along the separating axis, the plain distance
    assert signed_distance(red(0.0, 0.0), blue(0.3, 0.0, math.pi / 2)) == closest_distance(
        red(0.0, 0.0), blue(0.3, 0.0, math.pi / 2))


def test_signed_distance_of_a_sphere_with_its_centre_inside_a_box():
    d, _ = signed_distance(blue(), actuator(0.0, 0.48))     # 0.03 inside blue's lower edge
    assert d == pytest.approx(-(0.03 + 0.025))
    assert signed_distance(actuator(0.0, 0.48), blue())[0] == pytest.approx(-(0.03 + 0.025))
    outside = actuator(0.0, 0.44)                           # 0.01 below it: a gap
    assert signed_distance(blue(), outside) == closest_distance(blue(), outside)


def test_relative_features_with_the_signed_distance():
    f = relative_features(blue(0.0, 0.005), red(0.0, 0.2), signed=True)
    assert f[DISTANCE] == pytest.approx(-0.005)
    assert f[REL_X] == pytest.approx(0.0) and f[REL_Y] == pytest.approx(0.195)
    plain = relative_features(blue(), actuator(0.1, 0.0), other_velocity=(0.0, 0.5))
    signed = relative_features(blue(), actuator(0.1, 0.0), other_velocity=(0.0, 0.5),
                               signed=True)
    assert signed == pytest.approx(plain, abs=1e-15)  # apart: the same features


def test_sphere_reference_sees_the_box_from_the_outside():
    d, n = closest_distance(actuator(), blue())
    assert d == pytest.approx(0.425) and n == pytest.approx((0.0, 1.0))


def test_rounding_like_the_reference():
    f = relative_features(blue(), actuator(0.01234, 0.0), other_velocity=(0.0, 0.00512),
                          decimals=3)
    assert f[REL_X] == 0.012 and f[REL_VY] == 0.005


def test_unknown_shape_is_a_clear_error():
    odd = ObjectState("odd", 3, 7, (0.1, 0.1, 0.1), 0.0, 0.0)
    with pytest.raises(ValueError, match="unknown shape 7"):
        relative_features(odd, actuator())


def test_frame_transforms_are_inverse():
    p = to_local(0.3, -0.2, 0.7, 1.0, 2.0)
    assert to_global(0.3, -0.2, 0.7, *p) == pytest.approx((1.0, 2.0))
    v = vector_to_local(-2.5, 0.4, 0.1)
    assert vector_to_global(-2.5, *v) == pytest.approx((0.4, 0.1))


def test_local_change_is_in_the_old_frame_and_wrapped():
    old = blue(yaw=math.pi / 2)
    new = blue(0.0, 0.51, -math.pi + 0.01)
    # Moved +0.01 in global y = +0.01 along the old local x axis; yaw π/2 -> -π+0.01 is a
    # turn of +π/2 + 0.01, not -3π/2 + 0.01.
    change = local_change(old, new)
    assert change[0] == pytest.approx(0.01) and change[1] == pytest.approx(0.0, abs=1e-12)
    assert change[2] == pytest.approx(math.pi / 2 + 0.01)


def test_yaw_across_pi_is_a_small_change():
    old = blue(yaw=math.pi - 0.005)
    new = blue(yaw=-math.pi + 0.005)
    assert local_change(old, new)[2] == pytest.approx(0.01)


def test_apply_local_change_inverts_local_change():
    old = blue(0.1, 0.2, 2.9)
    new = blue(0.13, 0.18, -3.0)
    x, y, yaw = apply_local_change(old, local_change(old, new))
    assert (x, y, yaw) == pytest.approx((0.13, 0.18, -3.0))
    assert np.all(np.isfinite(local_change(old, new)))


def test_apply_local_change_rounds_the_world_displacement_to_decimals():
    # Block turned by 90°: the local change (0.0012, 0.0034) is (-0.0034, 0.0012) in the
    # world, rounded to (-0.003, 0.001); the yaw change is added as it is.
    old = blue(0.1, 0.2, math.pi / 2)
    x, y, yaw = apply_local_change(old, (0.0012, 0.0034, 0.0101), decimals=3)
    assert (x, y, yaw) == pytest.approx((0.1 - 0.003, 0.2 + 0.001, math.pi / 2 + 0.0101),
                                        abs=1e-12)
    x, y, _ = apply_local_change(old, (0.0012, 0.0034, 0.0101))
    assert (x, y) == pytest.approx((0.1 - 0.0034, 0.2 + 0.0012), abs=1e-12)


def test_box_sphere_shortcut_matches_the_corner_edge_search():
    from pushlearn_models.core import features

    rng = np.random.default_rng(7)
    for _ in range(500):
        box = blue(*rng.uniform(-0.5, 0.5, 2), rng.uniform(-math.pi, math.pi))
        ball = actuator(*rng.uniform(-0.6, 0.6, 2))
        fast = features.closest_distance(box, ball)  # box reference, sphere: the shortcut
        corners, _ = features.outline(box)
        d, corner, on_box = features._closest_corner_to_edge(((ball.x, ball.y),),
                                                             features._edges(corners))
        assert fast[0] == pytest.approx(d - 0.025, abs=1e-12)
        if d > 1e-9:
            n = ((corner[0] - on_box[0]) / d, (corner[1] - on_box[1]) / d)
            assert fast[1] == pytest.approx(n, abs=1e-9)


def test_relative_features_equal_their_parts_bit_for_bit():
    # relative_features shares one cos/sin of the reference yaw between distance, normal,
    # position and velocity; the result must be exactly that of the separate functions.
    rng = np.random.default_rng(11)
    for other_is_box in (False, True):
        for _ in range(300):
            ref = blue(*rng.uniform(-0.5, 0.5, 2), rng.uniform(-math.pi, math.pi))
            x, y = rng.uniform(-0.6, 0.6, 2)
            other = red(x, y, rng.uniform(-math.pi, math.pi)) if other_is_box else actuator(x, y)
            v_other, v_ref = tuple(rng.normal(0, 0.005, 2)), tuple(rng.normal(0, 0.005, 2))
            f = relative_features(ref, other, other_velocity=v_other, ref_velocity=v_ref)
            d, (nx, ny) = closest_distance(ref, other)
            closing = nx * (v_other[0] - v_ref[0]) + ny * (v_other[1] - v_ref[1])
            expected = (ref.id, other.id, d, closing,
                        *to_local(ref.x, ref.y, ref.yaw, other.x, other.y),
                        *vector_to_local(ref.yaw, *v_other))
            assert f.tolist() == list(expected)


def test_actuator_inside_the_block_measures_to_the_nearest_edge():
    # Centre 0.05 from the right end, 0.03 below the top face: the top face is nearest and
    # the normal (centre - closest point) points inwards, as in the reference.
    d, n = closest_distance(blue(), actuator(0.2, 0.52))
    assert d == pytest.approx(0.03 - 0.025)
    assert n == pytest.approx((0.0, -1.0))


# -- closest_distance against the scalar corner-edge search it replaced ---------------------
# The definition below is the one closest_distance had before its per-outline edges and
# shared cos/sin (kept here as the reference): the evaluation figures depend on every bit.

def _reference_outline(obj):
    if obj.shape == SHAPE_SPHERE:
        return ((obj.x, obj.y),), float(obj.scale[0])
    hx, hy = 0.5 * obj.scale[0], 0.5 * obj.scale[1]
    local = ((-hx, hy), (-hx, -hy), (hx, -hy), (hx, hy))
    return tuple(to_global(obj.x, obj.y, obj.yaw, px, py) for px, py in local), 0.0


def _reference_point_on_segment(ax, ay, bx, by, px, py):
    ex, ey = bx - ax, by - ay
    length2 = ex * ex + ey * ey
    if length2 == 0.0:
        return ax, ay
    t = ((px - ax) * ex + (py - ay) * ey) / length2
    t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
    return ax + t * ex, ay + t * ey


def _reference_corner_to_segment(corners, other_corners):
    if len(other_corners) == 1:
        segments = ((other_corners[0], other_corners[0]),)
    else:
        segments = tuple((other_corners[i], other_corners[(i + 1) % len(other_corners)])
                         for i in range(len(other_corners)))
    best = (math.inf, None, None)
    for px, py in corners:
        for (ax, ay), (bx, by) in segments:
            qx, qy = _reference_point_on_segment(ax, ay, bx, by, px, py)
            d = math.hypot(px - qx, py - qy)
            if d < best[0]:
                best = (d, (px, py), (qx, qy))
    return best


def _reference_closest_distance(ref, other):
    ref_corners, ref_radius = _reference_outline(ref)
    other_corners, other_radius = _reference_outline(other)
    d_other, corner, on_ref = _reference_corner_to_segment(other_corners, ref_corners)
    d_ref, corner_ref, on_other = _reference_corner_to_segment(ref_corners, other_corners)
    start, end = (corner_ref, on_other) if d_ref < d_other else (on_ref, corner)
    nx, ny = end[0] - start[0], end[1] - start[1]
    length = math.hypot(nx, ny)
    unit = (nx / length, ny / length) if length > 0.0 else (0.0, 0.0)
    return min(d_ref, d_other) - ref_radius - other_radius, unit


@pytest.mark.parametrize("ref, other, distance", [
    (blue(0.0, 0.0), red(0.0, 0.2), 0.0),                     # face to face, touching
    (blue(0.0, 0.0), red(0.4, 0.2), 0.0),                     # corner to corner, touching
    (blue(0.0, 0.0), red(0.0, 0.3), 0.1),                     # separated along y
    (blue(0.0, 0.0), red(0.6, 0.0), 0.2),                     # separated along x
    (blue(0.0, 0.0), red(0.0, 0.1), 0.0),                     # overlapping: a corner inside
    (blue(0.0, 0.0, math.pi / 2), red(0.2, 0.0), 0.0),        # turned, touching
    (blue(0.0, 0.0), red(0.0, 0.0), 0.1),                     # same centre: outline gap
    (actuator(0.0, -0.1), blue(0.0, 0.0), 0.025),             # sphere reference, box
])
def test_closest_distance_equals_the_scalar_search_on_known_boxes(ref, other, distance):
    assert closest_distance(ref, other) == _reference_closest_distance(ref, other)
    assert closest_distance(other, ref)[0] == _reference_closest_distance(other, ref)[0]
    assert closest_distance(ref, other)[0] == pytest.approx(distance, abs=1e-12)


def test_closest_distance_equals_the_scalar_search_bit_for_bit_on_random_pairs():
    rng = np.random.default_rng(23)
    for _ in range(2000):
        first = blue(*rng.uniform(-0.4, 0.4, 2), rng.uniform(-math.pi, math.pi))
        second = red(*rng.uniform(-0.4, 0.4, 2), rng.uniform(-math.pi, math.pi))
        ball = actuator(*rng.uniform(-0.6, 0.6, 2))
        for ref, other in ((first, second), (second, first), (ball, first), (ball, ball)):
            assert closest_distance(ref, other) == _reference_closest_distance(ref, other)


def test_outline_equals_to_global_of_the_local_corners_bit_for_bit():
    rng = np.random.default_rng(29)
    for _ in range(500):
        box = red(*rng.uniform(-1.0, 1.0, 2), rng.uniform(-math.pi, math.pi))
        assert outline(box) == _reference_outline(box)
