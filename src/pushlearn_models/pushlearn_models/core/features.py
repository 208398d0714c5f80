"""Relative interaction features of the gating model and the planar geometry behind them.

Thesis §4.3.1, Table 4.4: the actuator (or any second object) is described in the coordinate
frame of a reference object by the vector

    [id_ref, id_other, distance, closing, rel_x, rel_y, rel_vx, rel_vy]

* ``distance``: the closest corner–edge distance between the two outlines; a sphere is a
  single corner (its centre) whose radius is subtracted.
* ``closing`` (eq. 4.6): c = n · rv with n the unit vector from the closest point of the
  reference object towards the closest point of the other object (for a sphere: its centre)
  and rv = v_other − v_ref, the non-normalised relative velocity.
* ``rel_x, rel_y`` (eq. 4.7): the other object's position in the reference frame.
* ``rel_vx, rel_vy``: the other object's velocity (per-frame displacement, §4.3.1 "finite
  difference of the current and last position") rotated into the reference frame.

Plain ``math`` on floats instead of tiny numpy arrays: these functions run several times per
control frame and dominate nothing only when they stay in the microsecond range.
"""

from __future__ import annotations

import math

import numpy as np

from .overlap import box_overlap
from .state import SHAPE_BOX, SHAPE_SPHERE, ObjectState, wrap_angle

# Positions of the features in the relative feature vector (Table 4.4).
ID_REF, ID_OTHER, DISTANCE, CLOSING, REL_X, REL_Y, REL_VX, REL_VY = range(8)
N_FEATURES = 8
FEATURE_NAMES = ("id_ref", "id_other", "distance", "closing", "rel_x", "rel_y", "rel_vx",
                 "rel_vy")


def _into_frame(c: float, s: float, x: float, y: float):
    """A vector rotated by -yaw, given c = cos(yaw) and s = sin(yaw)."""
    return (c * x + s * y, -s * x + c * y)


def _out_of_frame(c: float, s: float, x: float, y: float):
    """A vector rotated by +yaw, given c = cos(yaw) and s = sin(yaw)."""
    return (c * x - s * y, s * x + c * y)


def to_local(ref_x: float, ref_y: float, ref_yaw: float, x: float, y: float):
    """A global point in the frame of a reference pose: T⁻¹ · p (eq. 4.1, 4.2, 4.7)."""
    return _into_frame(math.cos(ref_yaw), math.sin(ref_yaw), x - ref_x, y - ref_y)


def to_global(ref_x: float, ref_y: float, ref_yaw: float, x: float, y: float):
    """A point given in the frame of a reference pose back in world coordinates: T · q (4.3)."""
    c, s = math.cos(ref_yaw), math.sin(ref_yaw)
    return (ref_x + c * x - s * y, ref_y + s * x + c * y)


def vector_to_local(ref_yaw: float, vx: float, vy: float):
    """A free vector (velocity, displacement) rotated into a frame of orientation ``ref_yaw``."""
    return _into_frame(math.cos(ref_yaw), math.sin(ref_yaw), vx, vy)


def vector_to_global(ref_yaw: float, vx: float, vy: float):
    """A free vector given in a frame of orientation ``ref_yaw`` in world coordinates."""
    return _out_of_frame(math.cos(ref_yaw), math.sin(ref_yaw), vx, vy)


def outline(obj: ObjectState):
    """The planar outline used for distances: (corners in world coordinates, radius).

    A box contributes its four footprint corners (scale = full extents) and radius 0; a
    sphere its centre as the only corner and its radius (§4.3.1). The box corners are
    :func:`to_global` of (−hx, hy), (−hx, −hy), (hx, −hy), (hx, hy) with one cos/sin of the
    yaw shared between them (the same arithmetic, a quarter of the trigonometry)."""
    if obj.shape == SHAPE_SPHERE:
        return ((obj.x, obj.y),), float(obj.scale[0])
    if obj.shape == SHAPE_BOX:
        hx, hy = 0.5 * obj.scale[0], 0.5 * obj.scale[1]
        c, s = math.cos(obj.yaw), math.sin(obj.yaw)
        x, y = obj.x, obj.y
        return ((x + c * -hx - s * hy, y + s * -hx + c * hy),
                (x + c * -hx - s * -hy, y + s * -hx + c * -hy),
                (x + c * hx - s * -hy, y + s * hx + c * -hy),
                (x + c * hx - s * hy, y + s * hx + c * hy)), 0.0
    raise ValueError(f"object '{obj.name}' has unknown shape {obj.shape} "
                     f"(known: {SHAPE_SPHERE} sphere, {SHAPE_BOX} box)")


def _edges(corners):
    """The edges of a polygon outline as (ax, ay, ex, ey, |e|²): start corner a and edge
    vector e = b − a, computed once per outline instead of once per corner it is checked
    against. A single corner (sphere centre) is a point edge (e = 0)."""
    if len(corners) == 1:
        ((ax, ay),) = corners
        return ((ax, ay, 0.0, 0.0, 0.0),)
    edges = []
    for i, (ax, ay) in enumerate(corners):
        bx, by = corners[(i + 1) % len(corners)]
        ex, ey = bx - ax, by - ay
        edges.append((ax, ay, ex, ey, ex * ex + ey * ey))
    return edges


def _closest_corner_to_edge(corners, edges):
    """(distance, corner, closest point) of the closest pair of a corner and an edge: for
    each corner p and edge a + t·e, t = clamp((p − a)·e / |e|², 0, 1) (the point a itself
    for a point edge) and the distance |p − (a + t·e)|; the first smallest pair wins."""
    hypot = math.hypot
    best, best_corner, best_point = math.inf, None, None
    for px, py in corners:
        for ax, ay, ex, ey, length2 in edges:
            if length2 == 0.0:
                qx, qy = ax, ay
            else:
                t = ((px - ax) * ex + (py - ay) * ey) / length2
                t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
                qx, qy = ax + t * ex, ay + t * ey
            d = hypot(px - qx, py - qy)
            if d < best:
                best, best_corner, best_point = d, (px, py), (qx, qy)
    return best, best_corner, best_point


def _box_to_sphere(box: ObjectState, sphere: ObjectState, c: float, s: float):
    """closest_distance for a box reference and a sphere: the sphere centre against the
    box edges, computed in the box frame (the case of every gating-model feature); ``c``,
    ``s``: cos and sin of the box's yaw. Also returns the sphere centre in the box frame
    (eq. 4.7), which the relative features need as well."""
    px, py = _into_frame(c, s, sphere.x - box.x, sphere.y - box.y)
    hx, hy = 0.5 * box.scale[0], 0.5 * box.scale[1]
    if abs(px) <= hx and abs(py) <= hy:
        # Centre inside the outline: the nearest edge is still the closest corner-edge pair.
        if hx - abs(px) < hy - abs(py):
            qx, qy = math.copysign(hx, px), py
        else:
            qx, qy = px, math.copysign(hy, py)
    else:  # clamped to the outline (conditionals: cheaper than min/max calls)
        qx = hx if px > hx else (-hx if px < -hx else px)
        qy = hy if py > hy else (-hy if py < -hy else py)
    nx, ny = px - qx, py - qy
    d = math.hypot(nx, ny)
    unit = _out_of_frame(c, s, nx / d, ny / d) if d > 0.0 else (0.0, 0.0)
    return d - float(sphere.scale[0]), unit, (px, py)


def closest_distance(ref: ObjectState, other: ObjectState):
    """(distance, unit normal from ``ref`` towards ``other``) between two outlines (§4.3.1).

    Every corner of one outline is compared with every edge of the other; the smallest
    corner–edge distance minus the radii wins. The normal points from the closest point on
    ``ref`` to the closest point on ``other`` (for a sphere: its centre); it is (0, 0) when
    the two points coincide.
    """
    if ref.shape == SHAPE_BOX and other.shape == SHAPE_SPHERE:
        distance, unit, _ = _box_to_sphere(ref, other, math.cos(ref.yaw), math.sin(ref.yaw))
        return distance, unit
    ref_corners, ref_radius = outline(ref)
    other_corners, other_radius = outline(other)
    d_other, corner, on_ref = _closest_corner_to_edge(other_corners, _edges(ref_corners))
    d_ref, corner_ref, on_other = _closest_corner_to_edge(ref_corners, _edges(other_corners))
    if d_ref < d_other:
        best, normal = d_ref, (on_other[0] - corner_ref[0], on_other[1] - corner_ref[1])
    else:
        best, normal = d_other, (corner[0] - on_ref[0], corner[1] - on_ref[1])
    length = math.hypot(*normal)
    unit = (normal[0] / length, normal[1] / length) if length > 0.0 else (0.0, 0.0)
    return best - ref_radius - other_radius, unit


def signed_distance(ref: ObjectState, other: ObjectState):
    """``closest_distance`` that is negative where the outlines overlap: minus the
    penetration depth (two boxes: ``overlap.box_overlap``; a sphere whose centre lies inside a
    box: its depth inside plus its radius). The corner-edge distance is positive for overlapping
    outlines too (the distance of a corner inside the other outline to its nearest edge), so
    that a gap and an overlap of the same size look alike; an open-loop prediction that
    pushes one block into another must see the overlap as contact."""
    if ref.shape == SHAPE_BOX and other.shape == SHAPE_BOX:
        overlap = box_overlap((ref.x, ref.y, ref.yaw), (ref.scale[0], ref.scale[1]),
                              (other.x, other.y, other.yaw), (other.scale[0], other.scale[1]))
        if overlap is not None:
            return -overlap[0], overlap[1]
    elif SHAPE_SPHERE in (ref.shape, other.shape) and SHAPE_BOX in (ref.shape, other.shape):
        box, sphere = (ref, other) if ref.shape == SHAPE_BOX else (other, ref)
        px, py = to_local(box.x, box.y, box.yaw, sphere.x, sphere.y)
        inside = min(0.5 * box.scale[0] - abs(px), 0.5 * box.scale[1] - abs(py))
        if inside >= 0.0:
            _, unit = closest_distance(ref, other)
            return -(inside + float(sphere.scale[0])), unit
    return closest_distance(ref, other)


def relative_features(ref: ObjectState, other: ObjectState,
                      other_velocity=(0.0, 0.0), ref_velocity=(0.0, 0.0),
                      decimals: int | None = None, signed: bool = False) -> np.ndarray:
    """The relative interaction feature vector of ``other`` in the frame of ``ref``
    (Table 4.4, eq. 4.6, 4.7). Velocities are global vectors in the unit the caller chooses
    (the gating model passes per-frame displacements, §4.3.1). ``decimals`` rounds every
    feature like the thesis's reference implementation (3); None keeps full precision.
    ``signed``: the distance is ``signed_distance`` (negative for overlapping outlines; the
    object-object pairs), else the corner-edge distance of §4.3.1."""
    c, s = math.cos(ref.yaw), math.sin(ref.yaw)
    if signed:
        distance, (nx, ny) = signed_distance(ref, other)
        rel_x, rel_y = _into_frame(c, s, other.x - ref.x, other.y - ref.y)
    elif ref.shape == SHAPE_BOX and other.shape == SHAPE_SPHERE:
        distance, (nx, ny), (rel_x, rel_y) = _box_to_sphere(ref, other, c, s)
    else:
        distance, (nx, ny) = closest_distance(ref, other)
        rel_x, rel_y = _into_frame(c, s, other.x - ref.x, other.y - ref.y)
    ovx, ovy = other_velocity
    rvx, rvy = ovx - ref_velocity[0], ovy - ref_velocity[1]
    closing = nx * rvx + ny * rvy
    rel_vx, rel_vy = _into_frame(c, s, ovx, ovy)
    features = np.array((ref.id, other.id, distance, closing, rel_x, rel_y, rel_vx, rel_vy),
                        dtype=float)
    if decimals is not None:
        np.round(features, decimals, out=features)
    return features


def local_change(old: ObjectState, new: ObjectState) -> np.ndarray:
    """The change [dx, dy, dyaw] from ``old`` to ``new`` in the frame of ``old`` (§4.3,
    T_pre⁻¹ applied to the displacement, eq. 4.4); dyaw wrapped to (−π, π]."""
    dx, dy = vector_to_local(old.yaw, new.x - old.x, new.y - old.y)
    return np.array((dx, dy, wrap_angle(new.yaw - old.yaw)))


def apply_local_change(obj: ObjectState, change,
                       decimals: int | None = None) -> tuple[float, float, float]:
    """The pose (x, y, yaw) reached from ``obj`` by a change given in its own frame — the
    inverse of :func:`local_change`; the yaw is wrapped to (−π, π]. With ``decimals`` the
    displacement is rounded in world coordinates (numpy's round half to even), as the
    thesis's reference implementation rounds a predicted change before adding it."""
    gx, gy = vector_to_global(obj.yaw, float(change[0]), float(change[1]))
    if decimals is not None:
        gx, gy = float(np.round(gx, decimals)), float(np.round(gy, decimals))
    return obj.x + gx, obj.y + gy, wrap_angle(obj.yaw + float(change[2]))
