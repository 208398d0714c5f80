"""Non-penetration of two rigid boxes on the plane: how deep their footprints overlap, and
the poses that leave them touching instead.

Two rigid blocks cannot overlap. A prediction chained from learned per-object changes
knows nothing of this: a block predicted a step into another stays inside it. The
separating-axis test finds the overlap and the shortest translation that clears it (the
minimum translation vector); a prediction may then push the two apart along it. This is the
geometry the world state carries (poses and footprint extents), nothing learned.

Poses are (x, y, yaw) in the world frame (m, rad); extents (full width along the box's own
x, full width along its own y) in m, as ``ObjectState.scale`` gives them for a box.

``separate`` applies this to a predicted frame of either model with object pairs
(``gating.separation_share``, ``interaction.separation_share``).
"""

from __future__ import annotations

import math
from collections.abc import Callable

from .state import SHAPE_BOX, ObjectState, WorldState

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


def pose_of(obj: ObjectState) -> Pose:
    """(x, y, yaw) of ``obj``."""
    return (obj.x, obj.y, obj.yaw)


def separate(world: WorldState, objects: list[ObjectState], causes: set[str],
             near: dict[str, tuple[str, ...]], share: float,
             moved_to: Callable[[ObjectState, float, float, float], ObjectState]) -> None:
    """Non-penetration of the predicted ``objects`` of ``world``'s next frame (in place, in
    the order of ``world.objects``): two movable boxes whose outlines overlap, one of them
    predicted to move, are pushed apart along their separating axis until they touch
    (``separated``; rigid blocks cannot overlap). Only the pairs of ``near`` (the movable
    objects within reach of each, ``object_pairs.Neighbours.of(world)``) are looked at. The
    effect takes ``share`` of the depth, the cause the rest: the cause is the one the
    actuator is predicted to move (``causes``), else the one another object is predicted to
    move, the effect the other; between two alike each takes half. ``moved_to(old, x, y,
    yaw)`` builds a moved object from its state in ``world`` (with the velocity the model
    gives a predicted step). Repeated while a pair was pushed apart (an effect moved
    becomes a cause in turn), at most once per object. Predictions only: nothing learned
    changes."""
    before = {obj.name: obj for obj in world.objects}
    index = {obj.name: i for i, obj in enumerate(objects)}
    # 0: moved by the actuator, 1: by another object, 2: not predicted to move
    rank = {obj.name: 0 if obj.name in causes else 1 + (pose_of(obj) == pose_of(before[obj.name]))
            for obj in objects}
    for _ in range(len(objects)):
        resolved = False
        for name, others in near.items():
            for other in others:
                a, b = objects[index[name]], objects[index[other]]
                if (other < name or a.shape != SHAPE_BOX or b.shape != SHAPE_BOX
                        or rank[name] == rank[other] == 2):
                    continue
                if rank[other] < rank[name]:
                    a, b = b, a  # a: the cause, b: its effect
                effect_share = share if rank[a.name] != rank[b.name] else 0.5
                poses = separated(pose_of(a), tuple(a.scale[:2]), pose_of(b), tuple(b.scale[:2]),
                                  effect_share, TOUCHING)
                if poses is None:
                    continue
                for obj, pose in zip((a, b), poses, strict=True):
                    objects[index[obj.name]] = moved_to(before[obj.name], *pose)
                if effect_share > 0.0:  # the effect moved: another object's cause in turn
                    rank[b.name] = min(rank[b.name], 1)
                resolved = True
        if not resolved:
            return
