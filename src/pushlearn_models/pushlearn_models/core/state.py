"""Plain world-state values the learning core works on (thesis §4.1, Table A.1).

The models are planar: an object is described by its position (x, y) on the table, its
yaw and the corresponding velocities. These dataclasses are what the ROS adapters build
from ``pushlearn_msgs/WorldState`` and what the offline evaluation builds from bags.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from pushlearn_common.applied_status import REPORTED_STATUSES

SHAPE_SPHERE = 0
SHAPE_BOX = 1

# Action commands (thesis §4.1.2), the same values as pushlearn_msgs/ActuatorCommand.
CMD_NOTHING = 0
CMD_MOVE = 1
CMD_GRAB = 2
CMD_RELEASE = 3

# Why the action the simulator applied to reach a frame is what it is (APPLIED_UNKNOWN,
# "not reported", has no AppliedAction: WorldState.applied is None).
APPLIED_STATUSES = REPORTED_STATUSES

# Name of the actuator in every scenario shipped with pushlearn_sim.
ACTUATOR_NAME = "actuator"


def wrap_angle(angle: float) -> float:
    """Wrap an angle to (-pi, pi] so that orientation differences never exceed half a turn."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


@dataclass(frozen=True)
class ObjectState:
    """One object: identity, shape and planar pose/velocity in the world frame (SI units).

    ``scale`` follows ModelState: sphere -> (radius, radius, radius); box -> full extents.
    """

    name: str
    id: int
    shape: int
    scale: tuple[float, float, float]
    x: float
    y: float
    yaw: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    wz: float = 0.0
    is_static: bool = False

    def moved(self, x: float, y: float, yaw: float) -> ObjectState:
        """The same object at another pose (velocities kept)."""
        return self.with_motion(x, y, yaw, self.vx, self.vy, self.wz)

    def with_motion(self, x: float, y: float, yaw: float, vx: float, vy: float,
                    wz: float) -> ObjectState:
        """The same object at another pose and velocity. The models build one per object
        and predicted frame, so this copies the field dict instead of running the frozen
        dataclass __init__ (one object.__setattr__ per field; dataclasses.replace costs
        more still): about half the time."""
        state = object.__new__(type(self))
        fields = state.__dict__
        fields.update(self.__dict__)
        fields["x"], fields["y"], fields["yaw"] = x, y, yaw
        fields["vx"], fields["vy"], fields["wz"] = vx, vy, wz
        return state


@dataclass(frozen=True)
class Action:
    """An action primitive: command and planar velocity in m/s (thesis §4.1.2)."""

    vx: float = 0.0
    vy: float = 0.0
    cmd: int = CMD_MOVE

    @property
    def vector(self) -> tuple[float, float]:
        return (self.vx, self.vy)


@dataclass(frozen=True)
class AppliedAction:
    """What the simulator applied to reach a frame from the one before it: the command kind
    and planar velocity it used (m/s, after capping) and why (an ``APPLIED_*`` status)."""

    action: Action
    status: int


@dataclass(frozen=True)
class WorldState:
    """All objects at one control frame; ``run`` changes with every reset of the world.
    ``applied`` is what the simulator applied to reach this frame, None where that is not
    known (a prediction, a world state of a bag recorded before it was reported)."""

    frame: int
    objects: tuple[ObjectState, ...]
    run: int = 0
    time: float = 0.0
    applied: AppliedAction | None = None
    _by_name: dict = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "_by_name", {o.name: o for o in self.objects})

    def get(self, name: str) -> ObjectState:
        try:
            return self._by_name[name]
        except KeyError as err:
            known = ", ".join(sorted(self._by_name)) or "none"
            raise KeyError(
                f"no object named '{name}' in the world state (known: {known})"
            ) from err

    def __contains__(self, name: str) -> bool:
        return name in self._by_name

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.objects)

    def with_objects(self, objects, frame: int | None = None) -> WorldState:
        """A copy holding other object states (and optionally another frame number), with
        no applied action: such a state is no frame the simulator reached."""
        return WorldState(frame=self.frame if frame is None else frame, objects=tuple(objects),
                          run=self.run, time=self.time)


@dataclass(frozen=True)
class Target:
    """A move-to-target goal: the named object's desired planar pose (thesis §5.3)."""

    object: str
    x: float
    y: float
    yaw: float

    def errors(self, world: WorldState) -> tuple[float, float]:
        """(position error in m, |wrapped yaw error| in rad) of the object in ``world``."""
        obj = world.get(self.object)
        return (math.hypot(self.x - obj.x, self.y - obj.y), abs(wrap_angle(self.yaw - obj.yaw)))


def is_continuation(previous: WorldState, current: WorldState) -> bool:
    """True when ``current`` directly follows ``previous`` in the same run, i.e. the pair is
    an interaction the models may learn from. A reset (new run id) or a restarted, skipped or
    repeated frame counter starts a new episode instead."""
    return current.run == previous.run and current.frame == previous.frame + 1
