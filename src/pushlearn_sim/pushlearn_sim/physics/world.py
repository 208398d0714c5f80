"""The simulated world of thesis §5.1 in PyBullet: a kinematic spherical actuator pushing
boxes on a table, stepped in control frames (thesis: 0.001 s physics step, 10 steps per
frame = 100 Hz).

Settings that make the world deterministic and close to the thesis's Gazebo/ODE world:

- Each world has its own DIRECT client, so several worlds coexist in one process.
- The actuator is kinematic (base mass 0): its velocity is set once per control frame with
  ``resetBaseVelocity`` and it follows the command exactly, never pushed back by objects;
  its orientation stays 0 (thesis §5.1). Its scenario mass (10 kg) is what made it
  practically unstoppable in the thesis.
- 50 solver iterations and ``deterministicOverlappingPairs``: the same commands give
  bit-identical states.
- ``reset`` parks all bodies apart, steps once (Bullet forgets its cached contacts) and then
  places them at their start poses: the state is bit-identical to a freshly built world.
- Commands are sanitised here: a non-finite velocity is rejected (the actuator stops) and the
  planar speed is capped at ``max_speed`` (thesis §4.1.2: 0.5 m/s).
- Optional command jitter reproduces the asynchronous-command noise of thesis §5.1.2
  (source 3): a new velocity takes effect up to ``command_jitter_steps`` physics steps late,
  drawn from a generator seeded with ``(seed, run)``.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
import pybullet

from .scenario import ACTUATOR_NAME, ObjectSpec, Scenario

_PARK_OFFSET = 1000.0
_PARK_SPACING = 10.0
_MIN_QUAT_NORM = 1e-9
STATE_COLUMNS = ("x", "y", "z", "qx", "qy", "qz", "qw", "vx", "vy", "vz", "wx", "wy", "wz")


class CommandStatus(enum.Enum):
    """What the world did with a velocity command."""

    ACCEPTED = "accepted"
    CAPPED = "capped"  # speed above max_speed, scaled down to it
    REJECTED = "rejected"  # not finite: the actuator stops


class PoseError(ValueError):
    """A pose that cannot be applied (unknown object, non-finite value, zero quaternion)."""


@dataclass(frozen=True)
class ContactPoint:
    """A contact with normal force > 0; ``normal`` points from object_b towards object_a and
    ``position`` lies on object_b (world frame, m). ``distance`` < 0 is penetration."""

    object_a: str
    object_b: str
    position: tuple[float, float, float]
    normal: tuple[float, float, float]
    normal_force: float
    distance: float


@dataclass(frozen=True, eq=False)
class WorldSnapshot:
    """The world at one control frame: row i of ``state`` belongs to ``objects[i]``.

    ``state`` columns: position (x, y, z), orientation quaternion (x, y, z, w), linear
    velocity, angular velocity, all in the world frame (``STATE_COLUMNS``).
    ``time`` is the simulated time in s, monotonic across resets; ``frame`` restarts at 0
    with every reset and ``run`` counts the resets.
    """

    frame: int
    run: int
    time: float
    objects: tuple[ObjectSpec, ...]
    state: np.ndarray
    contacts: tuple[ContactPoint, ...]

    @property
    def positions(self) -> np.ndarray:
        return self.state[:, 0:3]

    @property
    def orientations(self) -> np.ndarray:
        return self.state[:, 3:7]

    @property
    def linear_velocities(self) -> np.ndarray:
        return self.state[:, 7:10]

    @property
    def angular_velocities(self) -> np.ndarray:
        return self.state[:, 10:13]

    def index(self, name: str) -> int:
        for i, spec in enumerate(self.objects):
            if spec.name == name:
                return i
        raise KeyError(name)

    def yaw(self, name: str) -> float:
        """Rotation about z of one object, rad (planar world, REP-103)."""
        x, y, z, w = self.orientations[self.index(name)]
        return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


class World:
    """A PyBullet world built from a Scenario; advance it with ``step(vx, vy)``."""

    def __init__(self, scenario: Scenario, physics_step: float = 0.001,
                 steps_per_frame: int = 10, max_speed: float = 0.5,
                 solver_iterations: int = 50, command_jitter_steps: int = 0, seed: int = 0):
        _require(math.isfinite(physics_step) and physics_step > 0,
                 f"physics_step must be a finite number > 0, got {physics_step!r}")
        _require(_is_int(steps_per_frame) and steps_per_frame >= 1,
                 f"steps_per_frame must be an integer >= 1, got {steps_per_frame!r}")
        _require(math.isfinite(max_speed) and max_speed > 0,
                 f"max_speed must be a finite number > 0, got {max_speed!r}")
        _require(_is_int(solver_iterations) and solver_iterations >= 1,
                 f"solver_iterations must be an integer >= 1, got {solver_iterations!r}")
        _require(_is_int(command_jitter_steps) and 0 <= command_jitter_steps <= steps_per_frame,
                 f"command_jitter_steps must be an integer in [0, steps_per_frame], "
                 f"got {command_jitter_steps!r}")
        _require(_is_int(seed) and seed >= 0, f"seed must be an integer >= 0, got {seed!r}")
        self.scenario = scenario
        self.objects = scenario.objects
        self.physics_step = float(physics_step)
        self.steps_per_frame = int(steps_per_frame)
        self.frame_period = self.physics_step * self.steps_per_frame
        self.max_speed = float(max_speed)
        self.command_jitter_steps = int(command_jitter_steps)
        self.seed = int(seed)
        self._index = {spec.name: i for i, spec in enumerate(self.objects)}
        self._actuator = self._index[ACTUATOR_NAME]
        self._client = pybullet.connect(pybullet.DIRECT)
        self._build(solver_iterations)
        self._frame = 0
        self._run = 0
        self._physics_steps = 0
        self._velocity = (0.0, 0.0)
        self._rng = np.random.default_rng((self.seed, self._run))

    # ------------------------------------------------------------------ construction
    def _build(self, solver_iterations: int):
        c = self._client
        pybullet.setGravity(0.0, 0.0, self.scenario.gravity, physicsClientId=c)
        pybullet.setPhysicsEngineParameter(
            fixedTimeStep=self.physics_step, numSolverIterations=solver_iterations,
            numSubSteps=0, deterministicOverlappingPairs=1, physicsClientId=c)
        plane = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=c)
        self._ground = pybullet.createMultiBody(0.0, plane, physicsClientId=c)
        pybullet.changeDynamics(self._ground, -1, lateralFriction=self.scenario.ground_friction,
                                physicsClientId=c)
        self._bodies = [self._create_body(spec) for spec in self.objects]
        self._body_names = {body: spec.name
                            for body, spec in zip(self._bodies, self.objects, strict=True)}
        self._place_at_start()

    def _create_body(self, spec: ObjectSpec) -> int:
        c = self._client
        if spec.shape == "sphere":
            shape = pybullet.createCollisionShape(pybullet.GEOM_SPHERE, radius=spec.size[0],
                                                  physicsClientId=c)
        else:
            shape = pybullet.createCollisionShape(
                pybullet.GEOM_BOX, halfExtents=[0.5 * s for s in spec.size], physicsClientId=c)
        kinematic = spec.is_static or spec.name == ACTUATOR_NAME
        body = pybullet.createMultiBody(
            0.0 if kinematic else spec.mass, shape,
            basePosition=self._start_position(spec),
            baseOrientation=_yaw_quaternion(spec.start_yaw),
            useMaximalCoordinates=False, physicsClientId=c)
        pybullet.changeDynamics(body, -1, lateralFriction=spec.friction,
                                spinningFriction=spec.spinning_friction, physicsClientId=c)
        return body

    @staticmethod
    def _start_position(spec: ObjectSpec) -> tuple[float, float, float]:
        return (spec.start_x, spec.start_y, spec.half_height)

    def _place_at_start(self):
        c = self._client
        for body, spec in zip(self._bodies, self.objects, strict=True):
            pybullet.resetBasePositionAndOrientation(
                body, self._start_position(spec), _yaw_quaternion(spec.start_yaw),
                physicsClientId=c)
            pybullet.resetBaseVelocity(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                       physicsClientId=c)

    # ------------------------------------------------------------------ state
    @property
    def client_id(self) -> int:
        """The PyBullet physics client of this world (for inspection and benchmarks)."""
        return self._client

    def body_id(self, name: str) -> int:
        """The PyBullet body id of a scenario object."""
        return self._bodies[self._index[name]]

    @property
    def frame(self) -> int:
        """Control frames since the last reset."""
        return self._frame

    @property
    def run(self) -> int:
        """Number of resets since construction."""
        return self._run

    @property
    def time(self) -> float:
        """Simulated time in s, monotonic across resets."""
        return self._physics_steps * self.physics_step

    @property
    def velocity(self) -> tuple[float, float]:
        """The actuator velocity applied in the last frame, m/s."""
        return self._velocity

    def sanitise_velocity(self, vx: float, vy: float) -> tuple[tuple[float, float],
                                                               CommandStatus]:
        """(vx, vy) as the world applies it: non-finite -> (0, 0), speed capped at max_speed."""
        try:
            vx, vy = float(vx), float(vy)
        except (TypeError, ValueError):
            return (0.0, 0.0), CommandStatus.REJECTED
        if not (math.isfinite(vx) and math.isfinite(vy)):
            return (0.0, 0.0), CommandStatus.REJECTED
        speed = math.hypot(vx, vy)
        if speed > self.max_speed:
            # the unit direction first: an axis-aligned command is capped to exactly max_speed
            return ((vx / speed) * self.max_speed, (vy / speed) * self.max_speed), \
                CommandStatus.CAPPED
        return (vx, vy), CommandStatus.ACCEPTED

    def step(self, vx: float, vy: float) -> CommandStatus:
        """Advance one control frame with the actuator moving at (vx, vy) m/s (world frame)."""
        velocity, status = self.sanitise_velocity(vx, vy)
        c = self._client
        actuator = self._bodies[self._actuator]
        delay = 0
        if self.command_jitter_steps and velocity != self._velocity:
            delay = int(self._rng.integers(0, self.command_jitter_steps + 1))
        if delay:
            pybullet.resetBaseVelocity(actuator, (*self._velocity, 0.0), (0.0, 0.0, 0.0),
                                       physicsClientId=c)
            for _ in range(delay):
                pybullet.stepSimulation(physicsClientId=c)
        pybullet.resetBaseVelocity(actuator, (*velocity, 0.0), (0.0, 0.0, 0.0),
                                   physicsClientId=c)
        for _ in range(self.steps_per_frame - delay):
            pybullet.stepSimulation(physicsClientId=c)
        self._velocity = velocity
        self._physics_steps += self.steps_per_frame
        self._frame += 1
        return status

    def reset(self):
        """All objects back to their start poses at rest, frame 0, next run id.

        Bodies are parked apart and stepped once before being placed, so that Bullet drops
        its contact cache: the result is bit-identical to a freshly built world.
        """
        c = self._client
        for i, body in enumerate(self._bodies):
            pybullet.resetBasePositionAndOrientation(
                body, (_PARK_OFFSET + _PARK_SPACING * i, _PARK_OFFSET, _PARK_OFFSET),
                (0.0, 0.0, 0.0, 1.0), physicsClientId=c)
            pybullet.resetBaseVelocity(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                       physicsClientId=c)
        pybullet.stepSimulation(physicsClientId=c)
        self._place_at_start()
        self._frame = 0
        self._run += 1
        self._velocity = (0.0, 0.0)
        self._rng = np.random.default_rng((self.seed, self._run))

    def set_pose(self, name: str, x: float, y: float, z: float | None = None,
                 quaternion=(0.0, 0.0, 0.0, 1.0)) -> tuple[float, float, float, float]:
        """Teleport one object (velocities zeroed) and return the quaternion applied.

        ``z=None`` places it resting on the table. The quaternion (x, y, z, w) is
        normalised; the actuator's orientation always stays 0. Raises PoseError.
        """
        if name not in self._index:
            raise PoseError(f"unknown object {name!r}; known objects: "
                            f"{', '.join(self._index)}")
        spec = self.objects[self._index[name]]
        z = spec.half_height if z is None else z
        try:
            position = tuple(float(v) for v in (x, y, z))
            quat = np.asarray(quaternion, dtype=float)
        except (TypeError, ValueError) as err:
            raise PoseError(f"pose of {name!r} is not numeric: {err}") from err
        if not all(math.isfinite(v) for v in position):
            raise PoseError(f"position of {name!r} must be finite, got {position}")
        if quat.shape != (4,) or not np.all(np.isfinite(quat)):
            raise PoseError(f"orientation of {name!r} must be 4 finite numbers (x, y, z, w)")
        norm = float(np.linalg.norm(quat))
        if norm < _MIN_QUAT_NORM:
            raise PoseError(f"orientation of {name!r} is a zero quaternion")
        applied = (0.0, 0.0, 0.0, 1.0) if name == ACTUATOR_NAME else tuple(
            float(v) for v in quat / norm)
        body = self._bodies[self._index[name]]
        pybullet.resetBasePositionAndOrientation(body, position, applied,
                                                 physicsClientId=self._client)
        pybullet.resetBaseVelocity(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                   physicsClientId=self._client)
        if name == ACTUATOR_NAME:
            self._velocity = (0.0, 0.0)
        return applied

    def snapshot(self) -> WorldSnapshot:
        """Poses, velocities and contacts (normal force > 0, ground excluded) of all objects."""
        c = self._client
        rows = []
        for body in self._bodies:
            position, orientation = pybullet.getBasePositionAndOrientation(body,
                                                                           physicsClientId=c)
            linear, angular = pybullet.getBaseVelocity(body, physicsClientId=c)
            rows.append(position + orientation + linear + angular)
        names = self._body_names
        contacts = tuple(
            ContactPoint(object_a=names[p[1]], object_b=names[p[2]], position=p[6],
                         normal=p[7], normal_force=p[9], distance=p[8])
            for p in pybullet.getContactPoints(physicsClientId=c)
            if p[9] > 0.0 and p[1] in names and p[2] in names)
        return WorldSnapshot(frame=self._frame, run=self._run, time=self.time,
                             objects=self.objects, state=np.array(rows), contacts=contacts)

    # ------------------------------------------------------------------ lifetime
    def close(self):
        if self._client is not None and pybullet.isConnected(self._client):
            pybullet.disconnect(self._client)
        self._client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: pybullet may already be gone
            pass


def _is_int(value) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def _require(condition: bool, message: str):
    if not condition:
        raise ValueError(message)
