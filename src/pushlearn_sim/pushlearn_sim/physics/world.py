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
  After anything implausible (below) it rebuilds the PyBullet world instead (measured
  4.4 ms for the thesis world and 10 ms for 25 objects, against 0.08 / 0.5 ms for parking),
  since a NaN can stay in Bullet's caches and corrupt every later run.
- The world never shows an implausible state (``pushlearn_common.plausibility``: non-finite,
  beyond the workspace or the velocity bounds, no unit quaternion): settings and poses
  outside the bounds are refused, and when a step (or a pose) produces such a state, the
  last plausible one is restored — positions, orientations, velocities and contacts, in a
  rebuilt PyBullet world when anything was not finite — and reported in ``last_restore``
  and ``restores``. The frame counter still advances: that frame's world did not move.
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
from pushlearn_common.plausibility import (
    MAX_SPEED,
    PHYSICS_STEP,
    SOLVER_ITERATIONS,
    STEPS_PER_FRAME,
    PlausibilityError,
    Range,
    check_integer,
    check_number,
    check_position,
    normalised_quaternion,
    state_problem,
)

from .scenario import ACTUATOR_NAME, ObjectSpec, Scenario

# Parked bodies lie outside the workspace, apart from each other; never shown (reset places
# them at their start poses before anything reads the state).
_PARK_OFFSET = 1000.0
_PARK_SPACING = 10.0
_SEED = Range(0, 2**63 - 1)  # a ROS integer parameter
STATE_COLUMNS = ("x", "y", "z", "qx", "qy", "qz", "qw", "vx", "vy", "vz", "wx", "wy", "wz")


class CommandStatus(enum.Enum):
    """What the world did with a velocity command."""

    ACCEPTED = "accepted"
    CAPPED = "capped"  # speed above max_speed, scaled down to it
    REJECTED = "rejected"  # not finite: the actuator stops


class PoseError(ValueError):
    """A pose that cannot be applied (unknown object, a value beyond the plausibility
    bounds, a zero quaternion)."""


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
        """Raises PlausibilityError (a ValueError) for a setting outside its bound."""
        self.physics_step = check_number(physics_step, "physics_step", PHYSICS_STEP)
        self.steps_per_frame = check_integer(steps_per_frame, "steps_per_frame",
                                             STEPS_PER_FRAME)
        self.max_speed = check_number(max_speed, "max_speed", MAX_SPEED)
        self.solver_iterations = check_integer(solver_iterations, "solver_iterations",
                                               SOLVER_ITERATIONS)
        self.command_jitter_steps = check_integer(
            command_jitter_steps, "command_jitter_steps (at most steps_per_frame)",
            Range(0, self.steps_per_frame))
        self.seed = check_integer(seed, "seed", _SEED)
        self.scenario = scenario
        self.objects = scenario.objects
        self.frame_period = self.physics_step * self.steps_per_frame
        self._index = {spec.name: i for i, spec in enumerate(self.objects)}
        self._actuator = self._index[ACTUATOR_NAME]
        self._client = pybullet.connect(pybullet.DIRECT)
        self._build()
        self._frame = 0
        self._run = 0
        self._physics_steps = 0
        self._velocity = (0.0, 0.0)
        self._rng = np.random.default_rng((self.seed, self._run))
        self.restores = 0
        self.last_restore: str | None = None
        self._implausible_since_build = False
        self._rows = self._read_rows()  # the state shown: always the last plausible one
        self._contacts = self._read_contacts()
        self._plausible_velocity = self._velocity
        problem = self._problem(self._rows, self._contacts)
        if problem is not None:
            self.close()
            raise PlausibilityError(f"scenario {scenario.name!r} at its start: {problem}")

    # ------------------------------------------------------------------ construction
    def _build(self):
        c = self._client
        pybullet.setGravity(0.0, 0.0, self.scenario.gravity, physicsClientId=c)
        pybullet.setPhysicsEngineParameter(
            fixedTimeStep=self.physics_step, numSolverIterations=self.solver_iterations,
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
        self._commit(f"the step to frame {self._frame}")
        return status

    def reset(self):
        """All objects back to their start poses at rest, frame 0, next run id.

        Bodies are parked apart and stepped once before being placed, so that Bullet drops
        its contact cache: the result is bit-identical to a freshly built world. After an
        implausible state (restored or found in the engine now) the PyBullet world is
        rebuilt instead, with the same result.
        """
        c = self._client
        if self._implausible_since_build or self._problem(self._read_rows(), ()) is not None:
            self._rebuild()
        else:
            for i, body in enumerate(self._bodies):
                pybullet.resetBasePositionAndOrientation(
                    body, (_PARK_OFFSET + _PARK_SPACING * i, _PARK_OFFSET, _PARK_OFFSET),
                    (0.0, 0.0, 0.0, 1.0), physicsClientId=c)
                pybullet.resetBaseVelocity(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                           physicsClientId=c)
            pybullet.stepSimulation(physicsClientId=c)
            if all(math.isfinite(v) for row in self._read_rows() for v in row):
                self._place_at_start()
            else:
                self._rebuild()
        self._frame = 0
        self._run += 1
        self._velocity = (0.0, 0.0)
        self._rng = np.random.default_rng((self.seed, self._run))
        self._commit("reset")

    def set_pose(self, name: str, x: float, y: float, z: float | None = None,
                 quaternion=(0.0, 0.0, 0.0, 1.0)) -> tuple[float, float, float, float]:
        """Teleport one object (velocities zeroed) and return the quaternion applied.

        ``z=None`` places it resting on the table. The position must lie within the
        workspace; the quaternion (x, y, z, w) is normalised without overflow (any four
        finite numbers not all zero); the actuator's orientation always stays 0. Raises
        PoseError naming the bound; the world is then unchanged.
        """
        if name not in self._index:
            raise PoseError(f"unknown object {name!r}; known objects: "
                            f"{', '.join(self._index)}")
        spec = self.objects[self._index[name]]
        z = spec.half_height if z is None else z
        try:
            position = check_position(x, y, z)
            unit = normalised_quaternion(*_four_components(quaternion))
        except PlausibilityError as err:
            raise PoseError(f"pose of {name!r}: {err}") from None
        applied = (0.0, 0.0, 0.0, 1.0) if name == ACTUATOR_NAME else unit
        body = self._bodies[self._index[name]]
        pybullet.resetBasePositionAndOrientation(body, position, applied,
                                                 physicsClientId=self._client)
        pybullet.resetBaseVelocity(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                   physicsClientId=self._client)
        velocity = self._velocity
        if name == ACTUATOR_NAME:
            self._velocity = (0.0, 0.0)
        if not self._commit(f"set_pose of {name!r}"):
            self._velocity = velocity
            raise PoseError(f"pose of {name!r} refused: {self.last_restore}")
        return applied

    def snapshot(self) -> WorldSnapshot:
        """Poses, velocities and contacts (normal force > 0, ground excluded) of all objects:
        the last plausible state."""
        return WorldSnapshot(frame=self._frame, run=self._run, time=self.time,
                             objects=self.objects, state=np.array(self._rows),
                             contacts=self._contacts)

    # ------------------------------------------------------------------ plausibility
    def _read_rows(self) -> list[tuple[float, ...]]:
        c = self._client
        rows = []
        for body in self._bodies:
            position, orientation = pybullet.getBasePositionAndOrientation(body,
                                                                           physicsClientId=c)
            linear, angular = pybullet.getBaseVelocity(body, physicsClientId=c)
            rows.append(position + orientation + linear + angular)
        return rows

    def _read_contacts(self) -> tuple[ContactPoint, ...]:
        names = self._body_names
        return tuple(
            ContactPoint(object_a=names[p[1]], object_b=names[p[2]], position=p[6],
                         normal=p[7], normal_force=p[9], distance=p[8])
            for p in pybullet.getContactPoints(physicsClientId=self._client)
            if p[9] > 0.0 and p[1] in names and p[2] in names)

    def _problem(self, rows, contacts) -> str | None:
        """The first implausible value of a state as one line, or None."""
        for spec, row in zip(self.objects, rows, strict=True):
            problem = state_problem(spec.name, row)
            if problem is not None:
                return problem
        for contact in contacts:
            values = (*contact.position, *contact.normal, contact.normal_force,
                      contact.distance)
            if not all(math.isfinite(v) for v in values):
                return (f"contact of {contact.object_a!r} and {contact.object_b!r} is not "
                        f"finite: {values}")
        return None

    def _commit(self, cause: str) -> bool:
        """Take the engine's state as the one shown when it is plausible (True); else put
        the last plausible state back into the engine and report it (False)."""
        rows, contacts = self._read_rows(), self._read_contacts()
        problem = self._problem(rows, contacts)
        if problem is None:
            self._rows, self._contacts = rows, contacts
            self._plausible_velocity = self._velocity
            return True
        self.restores += 1
        self.last_restore = (f"{cause} (run {self._run}) gave an implausible state: "
                             f"{problem}; the last plausible state was restored")
        if not all(math.isfinite(v) for row in rows for v in row):
            self._rebuild()  # a NaN may stay in the engine's caches
        self._implausible_since_build = True  # reset rebuilds
        c = self._client
        for body, row in zip(self._bodies, self._rows, strict=True):
            pybullet.resetBasePositionAndOrientation(body, row[0:3], row[3:7],
                                                     physicsClientId=c)
            pybullet.resetBaseVelocity(body, row[7:10], row[10:13], physicsClientId=c)
        self._velocity = self._plausible_velocity
        return False

    def _rebuild(self):
        """A new PyBullet world with the scenario at its start poses (as when constructed)."""
        pybullet.resetSimulation(physicsClientId=self._client)
        self._build()
        self._implausible_since_build = False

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


def _four_components(quaternion) -> tuple:
    try:
        components = tuple(quaternion)
    except TypeError:
        components = (quaternion,)
    if len(components) != 4:
        raise PlausibilityError(f"orientation must be 4 numbers (x, y, z, w), "
                                f"got {quaternion!r}")
    return components

