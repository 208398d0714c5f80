"""From preconditions to an actuator action: approach, circling and push (shared by both
models).

Thesis §3.3.2, §4.2.3, §4.3.2 and Appendix A.1. The inverse model (AIM) returns
*preconditions*: where the actuator should be relative to the object (``goal``, object frame)
and in which direction it should then move (``push``, object frame). The planner turns them
into an action every frame:

1. no preconditions → a move towards the object with a random component (§4.2.3: "a random
   action primitive in the general direction of the object");
2. actuator farther than ``close_distance`` (0.1 m) from the goal point → circle around the
   object at 0.04–0.06 m (Appendix A.1, Alg. A.1) so that the object is not pushed on the way;
3. closer than that but farther than ``close_enough`` (0.01 m) → straight to the goal point,
   unless ``contact_predicted`` says that this move would disturb the object (gating model,
   §4.3.2: the gate predicts contact; the model may still allow a push it predicts to be
   useful) — then circle instead;
4. at the goal point → the push itself, along the precondition's direction.

Pushes and approaches run at ``push_speed`` (0.3 m/s, §4.1.2), circling at
``circling_speed`` (0.4 m/s, the reference implementation). The thresholds and speeds are the
``move_to_target`` section of the config (``config.MoveToTargetConfig``); the ``thesis``
preset runs the steps above unchanged. The ``default`` preset adds three switches:

* ``straight_approach`` (improvement "tangent approach"): in step 2 the actuator moves
  straight to the goal point when that path keeps clear of the object
  (``straight_path_clear``) and circles only while the object is in the way; in step 3 a
  path that keeps clear is taken without asking ``contact_predicted`` (a gate that
  predicts contact a few centimetres from the outline would refuse it, circling backs
  off, and the two alternate for good);
* ``approach_standoff`` (improvement "approach along the push"): steps 2-4 aim at a point that
  far behind the goal point on the push line, and the push starts anywhere on that line;
  with ``push_line_band`` (improvement "steer along the push line") an actuator at the goal
  point that has drifted less than that beside the line pushes on, steering back onto it.

``YawFollower`` keeps the wrapped yaw difference of an episode on one branch near ±π.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from .config import SEAM_MARGIN_MAX, MoveToTargetConfig
from .features import closest_distance, local_change, to_global, to_local, vector_to_global
from .state import Action, ObjectState, Target

# A target counts as reached when ‖[dx, dy, dyaw]‖ is below this (§5.3.1); a model's act()
# then stops.
TARGET_REACHED = 0.01


def actuator_target_action(actuator: ObjectState, target: Target, speed: float) -> Action:
    """A target for the actuator itself: straight towards (target.x, target.y) at
    ``speed``, nothing once closer than ``TARGET_REACHED`` (no inverse model needed)."""
    dx, dy = target.x - actuator.x, target.y - actuator.y
    if math.hypot(dx, dy) < TARGET_REACHED:
        return Action(0.0, 0.0)
    return _scaled(dx, dy, speed)


def target_difference(obj: ObjectState, target: Target) -> np.ndarray:
    """The difference [dx, dy, dyaw] from the object to its target in the object's frame
    (§4.3.2 footnote 6), yaw wrapped so that π and −π+0.01 are 0.01 apart."""
    return local_change(obj, obj.moved(target.x, target.y, target.yaw))


class YawFollower:
    """Keeps the yaw difference of one move-to-target episode continuous across the ±π seam.

    The wrapped difference (§4.3.2 footnote 6 with issue 4's wrap) is ambiguous for a target
    about half a turn away: a block resting at yaw -0.001 asks for -π+0.001 where it asked for
    +π a frame ago, and the AIM turns to the opposite prototype (§4.4.1) and circles to its
    other side. ``follow`` keeps the representation w, w - 2π or w + 2π nearest to the last
    one as long as it stays within π + ``margin``; beyond that the block has been turned far
    enough the other way that the shorter way is the wrapped one again.

    The first difference of an episode is the wrapped one, unless it lies within
    ``seam_margin`` of ±π (improvement "one turn direction at the seam", §6.2): both ways
    round are then nearly as long, and the wrapped sign — which a few milliradians of the
    block's start yaw flip — would send targets that mirror each other around ±π opposite
    ways. There the turn of sign ``seam_direction`` (+1 counter-clockwise, -1 clockwise)
    is taken, at most ``2 seam_margin`` longer; ``seam_direction`` 0 takes the sign of
    ``side`` (``target_side``: the turn that swings the block towards its target) and
    keeps the wrapped difference when ``side`` is 0."""

    def __init__(self, margin: float = SEAM_MARGIN_MAX, seam_margin: float = 0.0,
                 seam_direction: int = 0):
        self.margin = float(margin)
        self.seam_margin = float(seam_margin)
        self.seam_direction = seam_direction
        self._last: float | None = None

    def reset(self) -> None:
        self._last = None

    def follow(self, wrapped: float, side: float = 0.0) -> float:
        value = wrapped
        if self._last is not None:
            nearest = min((wrapped, wrapped - 2.0 * math.pi, wrapped + 2.0 * math.pi),
                          key=lambda v: abs(v - self._last))
            if abs(nearest) <= math.pi + self.margin:
                value = nearest
        elif abs(wrapped) > math.pi - self.seam_margin:
            direction = self.seam_direction or (side > 0.0) - (side < 0.0)
            if wrapped * direction < 0:
                value = wrapped + direction * 2.0 * math.pi
        self._last = value
        return value


def target_side(obj: ObjectState, actuator: ObjectState, target: Target) -> float:
    """On which side of the push line the target lies: the cross product of the actuator
    → object and object → target vectors (> 0: to the left, m²). A block pushed off its
    centre pivots round its far end, and its centre swings to the side it turns to (left
    for a counter-clockwise turn), so the turn of this sign also moves it towards the
    target (``YawFollower``, improvement "one turn direction at the seam")."""
    return ((obj.x - actuator.x) * (target.y - obj.y)
            - (obj.y - actuator.y) * (target.x - obj.x))


def target_reached(obj: ObjectState, target: Target, tolerance: float) -> bool:
    """True when ‖[dx, dy, dyaw]‖ < tolerance (§5.3.1), with the yaw difference wrapped."""
    return float(np.linalg.norm(target_difference(obj, target))) < tolerance


def _scaled(vx: float, vy: float, speed: float) -> Action:
    norm = math.hypot(vx, vy)
    if norm == 0.0:
        return Action(0.0, 0.0)
    return Action(float(speed * vx / norm), float(speed * vy / norm))


def circling_action(obj: ObjectState, actuator: ObjectState, goal_local,
                    settings: MoveToTargetConfig, distance_decimals: int | None = None) -> Action:
    """Alg. A.1: keep the actuator 0.04–0.06 m from the object and move along the tangent that
    turns it the shorter way round towards the goal point (angles in the object frame).
    ``distance_decimals`` rounds the distance before it is compared, as the reference
    implementation rounds every distance it computes (§5.1.2: 3 decimals)."""
    distance, _ = closest_distance(obj, actuator)
    if distance_decimals is not None:
        distance = round(distance, distance_decimals)
    radial_x, radial_y = actuator.x - obj.x, actuator.y - obj.y   # object -> actuator
    if distance < settings.circle_min_distance:
        return _scaled(radial_x, radial_y, settings.circling_speed)
    if distance > settings.circle_max_distance:
        return _scaled(-radial_x, -radial_y, settings.circling_speed)
    act_x, act_y = to_local(obj.x, obj.y, obj.yaw, actuator.x, actuator.y)
    angle_difference = math.atan2(goal_local[1], goal_local[0]) - math.atan2(act_y, act_x)
    counter_clockwise = (angle_difference > 0.0) == (abs(angle_difference) < math.pi)
    sign = 1.0 if counter_clockwise else -1.0
    return _scaled(-sign * radial_y, sign * radial_x, settings.circling_speed)


def straight_path_clear(obj: ObjectState, actuator: ObjectState, goal_x: float, goal_y: float,
                        clearance: float) -> bool:
    """Improvement "tangent approach" (instead of circling the whole way, Alg. A.1): True when
    the straight path from the actuator to the goal point never comes nearer to the object's
    outline than ``clearance`` or than the goal point itself lies (checked every 0.01 m), so
    that moving straight there cannot push the object on the way."""
    def gap(x: float, y: float) -> float:
        return closest_distance(obj, actuator.moved(x, y, actuator.yaw))[0]

    need = min(clearance, gap(goal_x, goal_y)) - 1e-3
    length = math.hypot(goal_x - actuator.x, goal_y - actuator.y)
    steps = max(1, math.ceil(length / 0.01))
    return all(gap(actuator.x + k / steps * (goal_x - actuator.x),
                   actuator.y + k / steps * (goal_y - actuator.y)) >= need
               for k in range(steps))


# The phases of ``plan_step`` (what the action of a frame does).
EXPLORE, CIRCLE, STRAIGHT, APPROACH, PUSH = "explore", "circle", "straight", "approach", "push"


def plan_action(obj: ObjectState, actuator: ObjectState, preconditions,
                settings: MoveToTargetConfig,
                contact_predicted: Callable[[Action], bool] | None = None,
                rng: np.random.Generator | None = None, *, zero_push_stops: bool = False,
                distance_decimals: int | None = None) -> Action:
    """The actuator action for one frame of move-to-target (§4.3.2, §4.2.3): the action of
    ``plan_step``."""
    return plan_step(obj, actuator, preconditions, settings, contact_predicted, rng,
                     zero_push_stops=zero_push_stops, distance_decimals=distance_decimals)[1]


def plan_step(obj: ObjectState, actuator: ObjectState, preconditions,
              settings: MoveToTargetConfig,
              contact_predicted: Callable[[Action], bool] | None = None,
              rng: np.random.Generator | None = None, *, zero_push_stops: bool = False,
              distance_decimals: int | None = None) -> tuple[str, Action]:
    """(phase, action) for one frame of move-to-target (§4.3.2, §4.2.3); the phase is one
    of EXPLORE (no preconditions), CIRCLE, STRAIGHT (the straight approach from afar),
    APPROACH (the direct move within ``close_distance``) and PUSH.

    ``preconditions`` is None or a pair (goal, push) of 2-vectors in the object's frame: the
    actuator position the inverse model asks for and the direction to move from there.
    ``contact_predicted(action)`` (optional) tells whether a direct move would disturb the
    object; when it does, the actuator circles instead (without it, the direct move is
    always taken, as in the interaction model, §6.2). ``rng`` draws the random component of
    the no-precondition fallback (a fixed default seed keeps runs reproducible).
    A precondition without motion pushes through the object's centre, or with
    ``zero_push_stops`` is the zero action (the reference interaction model's push step).
    ``distance_decimals`` rounds the circling distance (``circling_action``).
    """
    if preconditions is None:
        rng = rng if rng is not None else np.random.default_rng(0)
        noise = rng.random(2) - 0.5
        return EXPLORE, _scaled(obj.x - actuator.x + noise[0], obj.y - actuator.y + noise[1],
                                settings.push_speed)
    goal_local, push_local = preconditions
    push_x, push_y = vector_to_global(obj.yaw, float(push_local[0]), float(push_local[1]))
    if push_x == 0.0 and push_y == 0.0 and not zero_push_stops:
        # A precondition without motion: push through the object's centre.
        push_x, push_y = obj.x - actuator.x, obj.y - actuator.y
    push = _scaled(push_x, push_y, settings.push_speed)
    goal_x, goal_y = to_global(obj.x, obj.y, obj.yaw, float(goal_local[0]),
                               float(goal_local[1]))
    if settings.approach_standoff > 0.0 and push != Action(0.0, 0.0):
        # Improvement "approach along the push": the goal point lies where the actuator was
        # during a push, i.e. touching (often inside) the object's outline, and no direct
        # move reaches it without touching the object elsewhere first (the gate refuses it,
        # circling backs off, and the two alternate). Approach a point ``approach_standoff``
        # behind it on the push line instead, and push from anywhere on that line.
        ux, uy = push.vx / settings.push_speed, push.vy / settings.push_speed
        rel_x, rel_y = actuator.x - goal_x, actuator.y - goal_y
        along = rel_x * ux + rel_y * uy
        beside = rel_y * ux - rel_x * uy    # signed offset to the left of the push line
        if (abs(beside) < settings.close_enough
                and -settings.approach_standoff - settings.close_enough <= along
                <= settings.close_enough):
            return PUSH, push
        if (abs(beside) < settings.push_line_band
                and abs(along) <= settings.close_enough):
            # Improvement "steer along the push line" (§6.2, the steps a target takes):
            # during a push that turns the object the goal point turns with it and the
            # actuator drifts off the line; instead of backing off to the approach point
            # and pushing again, push on with a sideways part (beside / (2
            # push_line_band)) that brings it back.
            steer = 0.5 * beside / settings.push_line_band
            return PUSH, _scaled(ux + steer * uy, uy - steer * ux, settings.push_speed)
        goal_x -= settings.approach_standoff * ux
        goal_y -= settings.approach_standoff * uy
        goal_local = to_local(obj.x, obj.y, obj.yaw, goal_x, goal_y)
    to_goal_x, to_goal_y = goal_x - actuator.x, goal_y - actuator.y
    distance = math.hypot(to_goal_x, to_goal_y)

    def path_clear() -> bool:
        return settings.straight_approach and straight_path_clear(
            obj, actuator, goal_x, goal_y, settings.circle_min_distance)

    if distance > settings.close_distance:
        if path_clear():
            return STRAIGHT, _scaled(to_goal_x, to_goal_y, settings.circling_speed)
        return CIRCLE, circling_action(obj, actuator, goal_local, settings, distance_decimals)
    if distance > settings.close_enough:
        direct = _scaled(to_goal_x, to_goal_y, settings.push_speed)
        if contact_predicted is not None and not path_clear() and contact_predicted(direct):
            return CIRCLE, circling_action(obj, actuator, goal_local, settings, distance_decimals)
        return APPROACH, direct
    return PUSH, push
