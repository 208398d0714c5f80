"""Non-penetration of two rigid boxes on the plane: how deep their footprints overlap, and
the poses that leave them touching instead.

Two rigid blocks cannot overlap. A prediction chained from learned per-object changes
knows nothing of this: a block predicted a step into another stays inside it. The
separating-axis test finds the overlap and the shortest translation that clears it (the
minimum translation vector); a prediction may then push the two apart along it. This is the
geometry the world state carries (poses and footprint extents), nothing learned.

Poses are (x, y, yaw) in the world frame (m, rad); extents (full width along the box's own
x, full width along its own y) in m, as ``ObjectState.scale`` gives them for a box.
"""

from __future__ import annotations

import math

Pose = tuple[float, float, float]
Extents = tuple[float, float]

# An overlap no deeper than this (m) counts as touching: what rounding leaves of an overlap
# just separated (about 1e-17 m), far below any contact the simulator resolves.
TOUCHING = 1e-9


def box_overlap(a: Pose, a_extents: Extents, b: Pose,
                b_extents: Extents) -> tuple[float, tuple[float, float]] | None:
    """(depth, unit axis from ``a`` towards ``b``) of two overlapping box footprints, or
    None when they do not overlap. Separating-axis test: the footprints overlap when their
    projections overlap on each of the four edge directions; the depth is the smallest of
    those four overlaps (how far ``b`` must move along that axis to clear ``a``)."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    ca, sa, cb, sb = math.cos(a[2]), math.sin(a[2]), math.cos(b[2]), math.sin(b[2])
    (wa, ha), (wb, hb) = a_extents, b_extents
    best = None
    for ux, uy in ((ca, sa), (-sa, ca), (cb, sb), (-sb, cb)):
        reach = 0.5 * (wa * abs(ux * ca + uy * sa) + ha * abs(uy * ca - ux * sa)
                       + wb * abs(ux * cb + uy * sb) + hb * abs(uy * cb - ux * sb))
        along = ux * dx + uy * dy
        overlap = reach - abs(along)
        if overlap <= 0.0:
            return None
        if best is None or overlap < best[0]:
            sign = 1.0 if along >= 0.0 else -1.0
            best = (overlap, (sign * ux, sign * uy))
    return best


def separated(a: Pose, a_extents: Extents, b: Pose, b_extents: Extents, share: float,
              tolerance: float = 0.0) -> tuple[Pose, Pose] | None:
    """The poses of two overlapping boxes moved apart along their separating axis until they
    touch: ``b`` by ``share`` of the overlap depth, ``a`` by the rest the other way (share 1:
    only ``b`` moves, 0.5: both alike, 0: only ``a``); orientations unchanged. None where they
    do not overlap by more than ``tolerance`` (m)."""
    found = box_overlap(a, a_extents, b, b_extents)
    if found is None or found[0] <= tolerance:
        return None
    depth, (ux, uy) = found
    back, on = (1.0 - share) * depth, share * depth
    return ((a[0] - back * ux, a[1] - back * uy, a[2]),
            (b[0] + on * ux, b[1] + on * uy, b[2]))
