"""The one set of plausibility bounds of the pushlearn graph: what a table-top push world
(thesis §5.1, Table 5.1) can hold, and the checks that refuse everything else.

The physics core (its settings, ``set_pose`` and every simulated frame), the scenario loader,
the simulator's parameters and the models' reading of world states (model node and offline
evaluation) all check against these bounds, so that the simulator never produces a world
that a model would refuse, and a value refused anywhere is refused everywhere. A value
outside its bound raises ``PlausibilityError`` with one line naming the field, the bound and
the value, e.g. ``position.x must be in [-10, 10] m, got 1e+06``.

Bounds (SI units, world frame, REP-103):

- Workspace: ``|x|, |y| <= 10 m`` and ``-1 <= z <= 10 m``. The thesis table is about 1 m
  across (objects start within 1.2 m of the actuator); the bound leaves room for any push
  and refuses the corrupted frames (NaN poses, bodies flying off or sinking through the
  table) that a learner must not see.
- Velocities: each linear component within ±100 m/s, each angular one within
  ±1000 rad/s (the actuator is capped at 0.5 m/s, thesis §4.1.2; pushed blocks stay below
  a few m/s).
- Orientations: four finite numbers, not all zero; normalised with a norm that cannot
  overflow or underflow (``normalised_quaternion``); a simulated state holds unit
  quaternions (squared norm within 1 ± 0.002).
- Objects: sizes (sphere radius, box extents) 1 mm to 10 m, masses 1 g to 1000 kg
  (static objects: 0 to 1000 kg), friction coefficients 0 to 10, start yaw within ±2π,
  ids within uint32 (``pushlearn_msgs/ModelState.id``), footprints that do not overlap at
  the start (two boxes in one place are pushed apart by the solver at once).
- Simulation: gravity (z) from -100 to 0 m/s², physics step 10 µs to 0.1 s, 1 to 1000
  physics steps per frame, actuator speed limit up to 10 m/s, 1 to 1000 solver iterations.

Pure Python (no numpy, no rclpy): any node may import it.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass


class PlausibilityError(ValueError):
    """A value outside its plausible range; the message is one line naming the field, the
    bound and the value."""


@dataclass(frozen=True)
class Range:
    """The closed interval [low, high] in ``unit`` (open at ``low`` when ``low_open``)."""

    low: float
    high: float
    unit: str = ""
    low_open: bool = False

    def __contains__(self, value) -> bool:
        # NaN fails every comparison
        above = self.low < value if self.low_open else self.low <= value
        return above and value <= self.high

    def __str__(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        return f"{'(' if self.low_open else '['}{_text(self.low)}, {_text(self.high)}]{unit}"


def _text(value) -> str:
    return str(value) if isinstance(value, int) else f"{value:g}"


WORKSPACE_HALF_WIDTH = 10.0
WORKSPACE_XY = Range(-WORKSPACE_HALF_WIDTH, WORKSPACE_HALF_WIDTH, "m")
WORKSPACE_Z = Range(-1.0, 10.0, "m")
LINEAR_VELOCITY = Range(-100.0, 100.0, "m/s")
ANGULAR_VELOCITY = Range(-1000.0, 1000.0, "rad/s")
SIZE = Range(0.001, 10.0, "m")
MASS = Range(0.001, 1000.0, "kg")
STATIC_MASS = Range(0.0, MASS.high, "kg")
FRICTION = Range(0.0, 10.0)
YAW = Range(-2.0 * math.pi, 2.0 * math.pi, "rad")
COLOR = Range(0.0, 1.0)
OBJECT_ID = Range(0, 2**32 - 1)
GRAVITY = Range(-100.0, 0.0, "m/s^2")
PHYSICS_STEP = Range(1e-5, 0.1, "s")
STEPS_PER_FRAME = Range(1, 1000)
MAX_SPEED = Range(0.0, 10.0, "m/s", low_open=True)
SOLVER_ITERATIONS = Range(1, 1000)
# A velocity command beyond this is a corrupted message, not a command; within it the
# simulator caps the speed at its max_speed.
COMMAND_VELOCITY = Range(-1000.0, 1000.0, "m/s")
# Components of a unit quaternion, with room for the physics engine's rounding.
UNIT_QUATERNION_COMPONENT = Range(-1.001, 1.001)
UNIT_QUATERNION_NORM_SQUARED = Range(0.998, 1.002)
# Footprints may touch (a grid of cubes side by side) but not overlap by more than this.
OVERLAP_TOLERANCE = 1e-6  # m

# Norms between these come from squares that neither overflow nor lose precision.
_MIN_DIRECT_NORM, _MAX_DIRECT_NORM = 1e-100, 1e100


def check_number(value, field: str, bound: Range) -> float:
    """``value`` as a float when it is a real number (not a bool) within ``bound``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise PlausibilityError(f"{field} must be a number in {bound}, got {value!r}")
    value = float(value)
    if value not in bound:
        raise PlausibilityError(f"{field} must be in {bound}, got {value:g}")
    return value


def check_integer(value, field: str, bound: Range) -> int:
    """``value`` as an int when it is an integer (not a bool) within ``bound``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) \
            or int(value) not in bound:
        raise PlausibilityError(f"{field} must be an integer in {bound}, got {value!r}")
    return int(value)


def check_position(x, y, z, field: str = "position") -> tuple[float, float, float]:
    """(x, y, z) within the workspace."""
    return (check_number(x, f"{field}.x", WORKSPACE_XY),
            check_number(y, f"{field}.y", WORKSPACE_XY),
            check_number(z, f"{field}.z", WORKSPACE_Z))


def normalised_quaternion(x, y, z, w, field: str = "orientation"
                          ) -> tuple[float, float, float, float]:
    """The unit quaternion of (x, y, z, w), any four finite numbers not all zero.

    The usual ``sqrt(x² + y² + z² + w²)`` is used where the squares can neither overflow nor
    vanish (so ordinary quaternions give the bits they always gave); otherwise the
    components are first divided by the largest magnitude, e.g. (1e200, 1e200, 1e200, 1e200)
    -> (0.5, 0.5, 0.5, 0.5), where the plain norm is inf and the result (0, 0, 0, 0)."""
    try:
        norm = math.sqrt(x * x + y * y + z * z + w * w)
    except (TypeError, ValueError, OverflowError):
        raise PlausibilityError(f"{field} must be 4 numbers (x, y, z, w), "
                                f"got {(x, y, z, w)!r}") from None
    if not _MIN_DIRECT_NORM <= norm <= _MAX_DIRECT_NORM:  # also NaN
        x, y, z, w = float(x), float(y), float(z), float(w)
        largest = max(abs(x), abs(y), abs(z), abs(w))
        if not math.isfinite(largest) or math.isnan(norm):
            raise PlausibilityError(f"{field} must be 4 finite numbers (x, y, z, w), "
                                    f"got ({x:g}, {y:g}, {z:g}, {w:g})")
        if largest == 0.0:
            raise PlausibilityError(f"{field} (0, 0, 0, 0) is a zero quaternion, "
                                    "not a rotation")
        x, y, z, w = x / largest, y / largest, z / largest, w / largest
        norm = math.sqrt(x * x + y * y + z * z + w * w)
    return (x / norm, y / norm, z / norm, w / norm)


def motion_within_bounds(x: float, y: float, vx: float, vy: float, wz: float) -> bool:
    """Whether a planar pose and velocity lie within the workspace and the velocity bounds
    (False for NaN). The models' per-frame check; the reason comes from ``check_motion``."""
    return (-WORKSPACE_HALF_WIDTH <= x <= WORKSPACE_HALF_WIDTH
            and -WORKSPACE_HALF_WIDTH <= y <= WORKSPACE_HALF_WIDTH
            and LINEAR_VELOCITY.low <= vx <= LINEAR_VELOCITY.high
            and LINEAR_VELOCITY.low <= vy <= LINEAR_VELOCITY.high
            and ANGULAR_VELOCITY.low <= wz <= ANGULAR_VELOCITY.high)


def check_motion(x, y, vx, vy, wz, prefix: str = ""):
    """Raise PlausibilityError naming the first of (x, y, vx, vy, wz) outside its bound."""
    for value, field, bound in ((x, "position.x", WORKSPACE_XY), (y, "position.y", WORKSPACE_XY),
                                (vx, "lin_vel.x", LINEAR_VELOCITY),
                                (vy, "lin_vel.y", LINEAR_VELOCITY),
                                (wz, "ang_vel.z", ANGULAR_VELOCITY)):
        check_number(value, f"{prefix}{field}", bound)


_STATE_BOUNDS = (
    *((f"position.{a}", WORKSPACE_XY) for a in "xy"), ("position.z", WORKSPACE_Z),
    *((f"orientation.{a}", UNIT_QUATERNION_COMPONENT) for a in "xyzw"),
    *((f"lin_vel.{a}", LINEAR_VELOCITY) for a in "xyz"),
    *((f"ang_vel.{a}", ANGULAR_VELOCITY) for a in "xyz"),
)


def state_within_bounds(row) -> bool:
    """Whether one body's state row (x, y, z, qx, qy, qz, qw, vx, vy, vz, wx, wy, wz; the
    physics core's ``STATE_COLUMNS``) is plausible: position within the workspace,
    velocities within their bounds and a unit quaternion (the physics engine keeps
    orientations normalised: another norm is a corrupted state). False for NaN."""
    x, y, z, qx, qy, qz, qw, vx, vy, vz, wx, wy, wz = row
    v, a = LINEAR_VELOCITY.high, ANGULAR_VELOCITY.high
    return (-WORKSPACE_HALF_WIDTH <= x <= WORKSPACE_HALF_WIDTH
            and -WORKSPACE_HALF_WIDTH <= y <= WORKSPACE_HALF_WIDTH
            and WORKSPACE_Z.low <= z <= WORKSPACE_Z.high
            and -v <= vx <= v and -v <= vy <= v and -v <= vz <= v
            and -a <= wx <= a and -a <= wy <= a and -a <= wz <= a
            and UNIT_QUATERNION_NORM_SQUARED.low <= qx * qx + qy * qy + qz * qz + qw * qw
            <= UNIT_QUATERNION_NORM_SQUARED.high)


def state_problem(name: str, row) -> str | None:
    """What is wrong with one body's state row (see ``state_within_bounds``): the first
    value outside its bound as one line, or None when the row is plausible."""
    if state_within_bounds(row):
        return None
    for value, (field, bound) in zip(row, _STATE_BOUNDS, strict=True):
        if value not in bound:
            return f"'{name}' {field} must be in {bound}, got {value:g}"
    qx, qy, qz, qw = row[3:7]
    norm_squared = qx * qx + qy * qy + qz * qz + qw * qw
    if norm_squared not in UNIT_QUATERNION_NORM_SQUARED:
        return (f"'{name}' orientation ({qx:g}, {qy:g}, {qz:g}, {qw:g}) must be a unit "
                f"quaternion (squared norm in {UNIT_QUATERNION_NORM_SQUARED}), "
                f"got {norm_squared:g}")
    return None


@dataclass(frozen=True)
class Footprint:
    """Where an object resting on the table covers it: a circle of ``radius`` (sphere) or
    a rectangle of ``half_x`` × ``half_y`` turned by ``yaw`` (box), centred at (x, y)."""

    x: float
    y: float
    yaw: float = 0.0
    radius: float | None = None
    half_x: float = 0.0
    half_y: float = 0.0

    def corners(self) -> list[tuple[float, float]]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return [(self.x + c * dx - s * dy, self.y + s * dx + c * dy)
                for dx, dy in ((self.half_x, self.half_y), (-self.half_x, self.half_y),
                               (-self.half_x, -self.half_y), (self.half_x, -self.half_y))]

    def axes(self) -> list[tuple[float, float]]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return [(c, s), (-s, c)]


def _rectangles_penetration(a: Footprint, b: Footprint) -> float:
    """Separating-axis test: the smallest overlap of the projections (< 0: apart)."""
    depth = math.inf
    corners_a, corners_b = a.corners(), b.corners()
    for ux, uy in a.axes() + b.axes():
        pa = [ux * px + uy * py for px, py in corners_a]
        pb = [ux * px + uy * py for px, py in corners_b]
        depth = min(depth, min(max(pa), max(pb)) - max(min(pa), min(pb)))
    return depth


def _circle_rectangle_penetration(circle: Footprint, box: Footprint) -> float:
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    dx, dy = circle.x - box.x, circle.y - box.y
    local_x, local_y = c * dx + s * dy, -s * dx + c * dy  # circle centre in the box frame
    outside_x = max(abs(local_x) - box.half_x, 0.0)
    outside_y = max(abs(local_y) - box.half_y, 0.0)
    if outside_x == 0.0 and outside_y == 0.0:  # centre inside the rectangle
        return circle.radius + min(box.half_x - abs(local_x), box.half_y - abs(local_y))
    return circle.radius - math.hypot(outside_x, outside_y)


def footprint_overlap(a: Footprint, b: Footprint) -> float:
    """How far two footprints overlap, m (<= 0: they are apart or touch)."""
    if a.radius is not None and b.radius is not None:
        return a.radius + b.radius - math.hypot(a.x - b.x, a.y - b.y)
    if a.radius is not None:
        return _circle_rectangle_penetration(a, b)
    if b.radius is not None:
        return _circle_rectangle_penetration(b, a)
    return _rectangles_penetration(a, b)


def footprints_overlap(a: Footprint, b: Footprint) -> bool:
    """Whether two footprints overlap by more than OVERLAP_TOLERANCE."""
    return footprint_overlap(a, b) > OVERLAP_TOLERANCE
