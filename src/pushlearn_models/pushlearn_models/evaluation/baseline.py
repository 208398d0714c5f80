"""Brute-force nearest-neighbour baseline in the manner of Lau et al. (thesis §2.3.2).

Lau et al. predict pushes by k-NN regression over every interaction they have seen. This
baseline stores every observed transition of every episode without any abstraction and
answers with the change of the single nearest stored one (k = 1, equally near ones
averaged; ``core.sample_memory.SampleMemory``), found by a linear scan:

* actuator: nearest stored action -> the actuator displacement it caused (world frame);
* every other object: nearest stored situation ``[rel_x, rel_y, tau * rel_vx, tau * rel_vy]``
  — the actuator's position and commanded velocity in the object's frame (§4.1.4: local
  features, predicted differences) — -> the object's change [dx, dy, dyaw] in its own frame.

``tau`` turns velocities into metres so one Euclidean metric covers both. ``act`` is the
matching inverse: it picks the stored push that makes the most progress per frame towards
the target (its change projected on the desired one), steers the actuator around the object
(via the corners of its outline grown by a clearance) to that push's start and repeats it.
It implements the same ``PushModel`` protocol as the gating and interaction models, so
every table of the evaluation carries a baseline row.
"""

from __future__ import annotations

import math

import numpy as np

from pushlearn_models.core.features import (
    apply_local_change,
    local_change,
    to_global,
    to_local,
    vector_to_global,
    vector_to_local,
)
from pushlearn_models.core.registry import register
from pushlearn_models.core.sample_memory import SampleMemory
from pushlearn_models.core.state import (
    ACTUATOR_NAME,
    CMD_MOVE,
    SHAPE_BOX,
    Action,
    ObjectState,
    Target,
    WorldState,
    is_continuation,
    wrap_angle,
)

VELOCITY_SCALE = 0.1  # tau (s): 0.5 m/s counts like 0.05 m of position difference
MOVED = 1e-4  # a stored change counts as a push when its norm exceeds this (m, rad)
ROTATION_RADIUS = 0.25  # m of arc per rad when comparing changes of position and yaw
PUSH_SPEED = 0.3  # m/s, pushing (as the thesis's reference implementation)
MOVE_SPEED = 0.4  # m/s, approaching / circling
CLOSE_ENOUGH = 0.01  # m: at the push start -> push (Table 5.3, eps_closeEnough)
CLEARANCE = 0.02  # m kept between actuator and object outline while circling
APPROACH = 0.05  # m behind the push start from where the actuator moves in straight
STRONG_PUSH = 0.25  # only pushes that changed the object by >= this share of the largest
CORNER_MARGIN = 0.005  # m the detour corners lie outside the clearance zone
AT_CORNER = 1e-3  # m: the actuator stands on a detour corner
STICKY_SHARE = 0.8  # keep the current push while it makes this share of the best progress


def _situation(obj: ObjectState, actuator: ObjectState, action: Action) -> np.ndarray:
    rel_x, rel_y = to_local(obj.x, obj.y, obj.yaw, actuator.x, actuator.y)
    rel_vx, rel_vy = vector_to_local(obj.yaw, action.vx, action.vy)
    return np.array((rel_x, rel_y, VELOCITY_SCALE * rel_vx, VELOCITY_SCALE * rel_vy))


@register("nearest_neighbour")
class NearestNeighbourModel:
    """k = 1 nearest-neighbour forward model over every stored transition (§2.3.2)."""

    kind = "nearest_neighbour"

    def __init__(self, config=None, actuator: str = ACTUATOR_NAME):
        self.actuator = actuator
        self._actuator = SampleMemory(2, 2)
        self._objects: dict[int, SampleMemory] = {}
        self._dt = 0.01
        self._push = None  # the stored push row act() currently follows

    # -- forward model -----------------------------------------------------------------
    def learn(self, world: WorldState, action: Action, next_world: WorldState) -> None:
        if not is_continuation(world, next_world) or self.actuator not in world:
            return
        if next_world.time > world.time:
            self._dt = next_world.time - world.time
        act0, act1 = world.get(self.actuator), next_world.get(self.actuator)
        self._actuator.learn_one(action.vector, (act1.x - act0.x, act1.y - act0.y))
        for obj in world.objects:
            if obj.name == self.actuator or obj.is_static or obj.name not in next_world:
                continue
            memory = self._objects.setdefault(obj.id, SampleMemory(4, 3))
            memory.learn_one(_situation(obj, act0, action),
                             local_change(obj, next_world.get(obj.name)))

    def predict(self, world: WorldState, action: Action) -> WorldState:
        objects = []
        actuator = world.get(self.actuator) if self.actuator in world else None
        for obj in world.objects:
            if obj.name == self.actuator:
                move = self._actuator.predict(action.vector)
                dx, dy = (0.0, 0.0) if move is None else (float(move[0]), float(move[1]))
                objects.append(obj.moved(obj.x + dx, obj.y + dy, obj.yaw))
                continue
            memory = self._objects.get(obj.id)
            change = None
            if memory is not None and actuator is not None and not obj.is_static:
                change = memory.predict(_situation(obj, actuator, action))
            objects.append(obj if change is None else obj.moved(*apply_local_change(obj, change)))
        return WorldState(frame=world.frame + 1, objects=tuple(objects), run=world.run,
                          time=world.time + self._dt)

    # -- inverse model -----------------------------------------------------------------
    def _desired_change(self, obj: ObjectState, target: Target) -> np.ndarray:
        dx, dy = vector_to_local(obj.yaw, target.x - obj.x, target.y - obj.y)
        return np.array((dx, dy, ROTATION_RADIUS * wrap_angle(target.yaw - obj.yaw)))

    def _best_push(self, obj: ObjectState, desired: np.ndarray):
        """The stored push (situation row, score) whose change best matches ``desired``."""
        memory = self._objects.get(obj.id)
        if memory is None or memory.size == 0 or not np.any(desired):
            return None
        changes = memory.outputs[: memory.size] * (1.0, 1.0, ROTATION_RADIUS)
        norms = np.linalg.norm(changes, axis=1)
        pushes = norms > max(MOVED, STRONG_PUSH * float(norms.max()))
        if not np.any(pushes):
            return None
        scores = np.full(memory.size, -np.inf)
        # progress towards the target per frame: the change projected on the desired one
        scores[pushes] = changes[pushes] @ desired / np.linalg.norm(desired)
        best = int(np.argmax(scores))
        if self._push is not None and self._push[0] == obj.id:
            current = self._push[1]
            if current < memory.size and scores[current] >= STICKY_SHARE * scores[best]:
                best = current
        self._push = (obj.id, best)
        return memory.inputs[best]

    def act(self, world: WorldState, target: Target) -> Action:
        obj, actuator = world.get(target.object), world.get(self.actuator)
        push = self._best_push(obj, self._desired_change(obj, target))
        if push is None:  # nothing learned about this object yet: move towards it
            return _towards(actuator, obj.x, obj.y, MOVE_SPEED, self._dt)
        start = to_global(obj.x, obj.y, obj.yaw, push[0], push[1])
        vx, vy = vector_to_global(obj.yaw, push[2], push[3])
        norm = math.hypot(vx, vy) or 1.0
        ux, uy = vx / norm, vy / norm
        if math.hypot(start[0] - actuator.x, start[1] - actuator.y) < CLOSE_ENOUGH:
            return Action(PUSH_SPEED * ux, PUSH_SPEED * uy, CMD_MOVE)
        # Reach the push start along the push direction, from a point APPROACH behind it
        # (outside the object's clearance zone); get to that point around the object.
        approach = _approach_point(obj, actuator, start, (ux, uy))
        if _distance_to_segment(actuator, approach, start) < CLOSE_ENOUGH:
            return _towards(actuator, start[0], start[1], MOVE_SPEED, self._dt)
        waypoint = _detour(obj, actuator, approach) or approach
        return _towards(actuator, waypoint[0], waypoint[1], MOVE_SPEED, self._dt)

    # -- bookkeeping -------------------------------------------------------------------
    def reset_episode(self) -> None:
        self._push = None

    def node_counts(self) -> dict[str, int]:
        counts = {"actuator transitions": self._actuator.size}
        counts.update({f"object {oid} transitions": m.size for oid, m in self._objects.items()})
        return counts

    def state_dict(self) -> dict:
        return {"kind": self.kind, "dt": self._dt, "actuator": self._actuator.state_dict(),
                "objects": {oid: m.state_dict() for oid, m in self._objects.items()}}


def _towards(actuator: ObjectState, x: float, y: float, speed: float, dt: float) -> Action:
    dx, dy = x - actuator.x, y - actuator.y
    dist = math.hypot(dx, dy)
    if dist == 0.0:
        return Action(0.0, 0.0, CMD_MOVE)
    v = min(speed, dist / dt)  # do not overshoot the point within one frame
    return Action(v * dx / dist, v * dy / dist, CMD_MOVE)


def _approach_point(obj: ObjectState, actuator: ObjectState, start, direction):
    """A point behind the push start, against the push direction, outside the clearance
    zone around the object (APPROACH, 2 APPROACH, ... back)."""
    hx, hy = _half_extents(obj, actuator)
    for k in range(1, 8):
        point = (start[0] - k * APPROACH * direction[0], start[1] - k * APPROACH * direction[1])
        px, py = to_local(obj.x, obj.y, obj.yaw, *point)
        if abs(px) >= hx or abs(py) >= hy:
            return point
    return point


def _distance_to_segment(actuator: ObjectState, a, b) -> float:
    ex, ey = b[0] - a[0], b[1] - a[1]
    length2 = ex * ex + ey * ey
    t = 0.0 if length2 == 0.0 else ((actuator.x - a[0]) * ex + (actuator.y - a[1]) * ey) / length2
    t = min(1.0, max(0.0, t))
    return math.hypot(actuator.x - a[0] - t * ex, actuator.y - a[1] - t * ey)


def _half_extents(obj: ObjectState, actuator: ObjectState) -> tuple[float, float]:
    margin = actuator.scale[0] + CLEARANCE
    if obj.shape == SHAPE_BOX:
        return 0.5 * obj.scale[0] + margin, 0.5 * obj.scale[1] + margin
    return obj.scale[0] + margin, obj.scale[0] + margin


def _segment_blocked(hx: float, hy: float, a, b) -> bool:
    """Does segment a-b (object frame) cross the box |x| < hx, |y| < hy? (slab test)"""
    t0, t1 = 0.0, 1.0
    for start, delta, half in ((a[0], b[0] - a[0], hx), (a[1], b[1] - a[1], hy)):
        if abs(delta) < 1e-12:
            if abs(start) >= half:
                return False
            continue
        ta, tb = sorted(((-half - start) / delta, (half - start) / delta))
        t0, t1 = max(t0, ta), min(t1, tb)
        if t0 >= t1:
            return False
    return True


def _detour(obj: ObjectState, actuator: ObjectState, goal) -> tuple[float, float] | None:
    """The next waypoint (world frame) on the shortest path to ``goal`` that keeps the
    actuator clear of the object: None when the straight path is free, else a corner of the
    object's outline grown by the clearance, walking round the object the shorter way."""
    hx, hy = _half_extents(obj, actuator)
    a = to_local(obj.x, obj.y, obj.yaw, actuator.x, actuator.y)
    g = to_local(obj.x, obj.y, obj.yaw, goal[0], goal[1])
    if not _segment_blocked(hx, hy, a, g):
        return None
    cx, cy = hx + CORNER_MARGIN, hy + CORNER_MARGIN
    corners = ((cx, cy), (-cx, cy), (-cx, -cy), (cx, -cy))  # counter-clockwise
    best = (math.inf, None)
    for first, corner in enumerate(corners):
        if _segment_blocked(hx, hy, a, corner):
            continue
        for step in (1, -1):
            path, index = [corner], first
            for _ in range(len(corners)):
                if not _segment_blocked(hx, hy, path[-1], g):
                    path.append(g)
                    length = math.dist(a, path[0]) + sum(
                        math.dist(p, q) for p, q in zip(path, path[1:], strict=False))
                    # standing on the first corner already: head for the next point
                    waypoint = path[1] if math.dist(a, path[0]) < AT_CORNER else path[0]
                    if length < best[0]:
                        best = (length, waypoint)
                    break
                index = (index + step) % len(corners)
                path.append(corners[index])
    if best[1] is None:  # inside the clearance zone: back off radially first
        return to_global(obj.x, obj.y, obj.yaw, a[0] * 2.0, a[1] * 2.0)
    return to_global(obj.x, obj.y, obj.yaw, *best[1])
