"""The one place where ROS messages become core values and back.

``pushlearn_msgs/WorldState`` -> ``core.state.WorldState`` (planar: x, y, yaw and their
velocities, thesis §4.1.1, Table 4.1), ``pushlearn_msgs/ActuatorCommand`` ->
``core.state.Action`` (§4.1.2), and a core world state -> message for publishing
predictions. Used by the model node and by the offline bag replay, so both see a frame the
same way. Frames that no model should learn from (NaN/inf, duplicate ids, unknown shapes,
values beyond the plausibility bounds that the simulator also holds,
``pushlearn_common.plausibility``: positions within the workspace, velocities, sizes,
normalisable quaternions; an unknown applied status) raise ``InvalidMessageError`` with the
reason. The applied action of a world state (``applied_status``, ``applied_cmd``,
``applied_velocity``) becomes ``WorldState.applied``; APPLIED_UNKNOWN, the value of a
publisher that does not fill it and of a bag recorded before it existed, becomes None.

The model node's per-frame path skips message objects: ``world_from_serialized`` reads the
serialized world state (``pushlearn_common.cdr``) with the same checks as ``world_from_msg``,
``WorldReader`` gives its worlds for a stream of one world's frames at a third of its cost;
``WorldSerializer`` and ``serialize_action`` give the bytes of ``world_to_msg`` and
``action_to_msg``.
"""

from __future__ import annotations

import math

from pushlearn_common.applied_status import APPLIED_UNKNOWN
from pushlearn_common.cdr import (
    NOT_REPORTED,
    AppliedFields,
    WorldFields,
    WorldLayout,
    WorldStateEncoder,
    decode_world_layout,
    decode_world_state,
    encode_actuator_command,
    stamp_parts,
)
from pushlearn_common.plausibility import (
    COMMAND_VELOCITY,
    LINEAR_VELOCITY,
    SIZE,
    PlausibilityError,
    Range,
    check_motion,
    check_number,
    motion_within_bounds,
    normalised_quaternion,
)

from pushlearn_models.core.state import (
    APPLIED_STATUSES,
    SHAPE_BOX,
    SHAPE_SPHERE,
    Action,
    AppliedAction,
    ObjectState,
    WorldState,
)

KNOWN_SHAPES = (SHAPE_SPHERE, SHAPE_BOX)
# ActuatorCommand: NOTHING, MOVE, GRAB, RELEASE.
KNOWN_COMMANDS = (0, 1, 2, 3)


class InvalidMessageError(ValueError):
    """A message that must not reach a model; the text says why."""


def _checked(value, what: str, bound: Range) -> float:
    try:
        return check_number(value, what, bound)
    except PlausibilityError as err:
        raise InvalidMessageError(str(err)) from None


def _sizes_within_bounds(scale) -> bool:
    return all(SIZE.low <= s <= SIZE.high for s in scale)


def quaternion_to_yaw(x: float, y: float, z: float, w: float,
                      field: str = "orientation") -> float:
    """Rotation about z of the quaternion (x, y, z, w), normalised without overflow, in
    (-pi, pi] (REP-103, ZYX order)."""
    try:
        x, y, z, w = normalised_quaternion(x, y, z, w, field)
    except PlausibilityError as err:
        raise InvalidMessageError(str(err)) from None
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def yaw_to_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a pure rotation by ``yaw`` about z."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def _first_bad_value(name: str, scale, position, linear, angular):
    """Raise InvalidMessageError naming the first value of an object beyond its bound."""
    try:
        for value, axis in zip(scale, "xyz", strict=True):
            check_number(value, f"'{name}' scale.{axis}", SIZE)
        check_motion(position[0], position[1], linear[0], linear[1], angular[2],
                     prefix=f"'{name}' ")
    except PlausibilityError as err:
        raise InvalidMessageError(str(err)) from None


def object_from_fields(name: str, object_id: int, shape: int, scale, position, orientation,
                       linear, angular, is_static: bool) -> ObjectState:
    """A core ``ObjectState`` from the fields of one ``pushlearn_msgs/ModelState``
    (``scale``, ``position``, ``linear``, ``angular``: x y z; ``orientation``: x y z w)."""
    name = str(name)
    if not name:
        raise InvalidMessageError("object without a name")
    shape = int(shape)
    if shape not in KNOWN_SHAPES:
        raise InvalidMessageError(f"object '{name}' has unknown shape {shape} "
                                  f"(known: {KNOWN_SHAPES})")
    # every value the model reads, and the scale
    if not (_sizes_within_bounds(scale) and motion_within_bounds(
            position[0], position[1], linear[0], linear[1], angular[2])):
        _first_bad_value(name, scale, position, linear, angular)
    scale = (float(scale[0]),) * 3 if shape == SHAPE_SPHERE else tuple(map(float, scale))
    return ObjectState(
        name=name, id=int(object_id), shape=shape, scale=scale,
        x=float(position[0]), y=float(position[1]),
        yaw=quaternion_to_yaw(*map(float, orientation), field=f"'{name}' orientation"),
        vx=float(linear[0]), vy=float(linear[1]), wz=float(angular[2]),
        is_static=bool(is_static),
    )


def object_from_msg(model) -> ObjectState:
    """A ``pushlearn_msgs/ModelState`` as a core ``ObjectState``."""
    pose = model.pose
    p, q, lin, ang = pose.position, pose.orientation, model.lin_vel, model.ang_vel
    return object_from_fields(model.name, model.id, model.shape,
                              (model.scale.x, model.scale.y, model.scale.z),
                              (p.x, p.y, p.z), (q.x, q.y, q.z, q.w), (lin.x, lin.y, lin.z),
                              (ang.x, ang.y, ang.z), model.is_static)


def applied_from_fields(fields: AppliedFields | None) -> AppliedAction | None:
    """The applied action of a world state; None when it is not reported (APPLIED_UNKNOWN, or
    a message of the format before it: ``fields`` None)."""
    if fields is None or fields.status == APPLIED_UNKNOWN:
        return None
    if fields.status not in APPLIED_STATUSES:
        raise InvalidMessageError(f"unknown applied_status {fields.status}")
    return AppliedAction(Action(vx=_checked(fields.vx, "applied_velocity.x", LINEAR_VELOCITY),
                                vy=_checked(fields.vy, "applied_velocity.y", LINEAR_VELOCITY),
                                cmd=int(fields.cmd)), int(fields.status))


def _applied_of_msg(msg) -> AppliedAction | None:
    velocity = msg.applied_velocity
    return applied_from_fields(AppliedFields(msg.applied_status, msg.applied_cmd,
                                             velocity.x, velocity.y))


def _world(frame: int, run: int, sec: int, nanosec: int, objects,
           applied: AppliedAction | None = None) -> WorldState:
    """A core ``WorldState`` of checked objects, refusing empty worlds and duplicates."""
    objects = tuple(objects)
    if not objects:
        raise InvalidMessageError("world state without objects")
    ids = [o.id for o in objects]
    if len(set(ids)) != len(ids):
        dup = sorted({i for i in ids if ids.count(i) > 1})
        raise InvalidMessageError(f"duplicate object ids {dup}")
    names = [o.name for o in objects]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise InvalidMessageError(f"duplicate object names {dup}")
    return WorldState(frame=int(frame), objects=objects, run=int(run),
                      time=float(sec) + 1e-9 * float(nanosec), applied=applied)


def world_from_msg(msg) -> WorldState:
    """A ``pushlearn_msgs/WorldState`` as a core ``WorldState`` (contacts are not used by the
    models). Raises ``InvalidMessageError`` for frames no model may learn from."""
    if len(msg.models) == 0:
        raise InvalidMessageError("world state without objects")
    stamp = msg.header.stamp
    return _world(msg.frame, msg.run, stamp.sec, stamp.nanosec,
                  (object_from_msg(m) for m in msg.models), _applied_of_msg(msg))


def world_from_fields(fields: WorldFields) -> WorldState:
    """A decoded serialized world state (``pushlearn_common.cdr.decode_world_state``) as a core
    ``WorldState``, with the checks of ``world_from_msg``."""
    return _world(fields.frame, fields.run, fields.sec, fields.nanosec,
                  (object_from_fields(m.name, m.id, m.shape, m.scale, m.dynamics[0:3],
                                      m.dynamics[3:7], m.dynamics[7:10], m.dynamics[10:13],
                                      m.is_static) for m in fields.models),
                  applied_from_fields(fields.applied))


def world_from_serialized(data: bytes) -> WorldState:
    """A serialized ``pushlearn_msgs/WorldState`` as a core ``WorldState``. Raises
    ``InvalidMessageError`` for frames no model may learn from, naming frame and run, and
    ``ValueError`` (not that subclass) for bytes that are no little-endian CDR WorldState."""
    return _checked_world(decode_world_state(data))


def _checked_world(fields: WorldFields) -> WorldState:
    try:
        return world_from_fields(fields)
    except InvalidMessageError as err:
        raise InvalidMessageError(f"frame {fields.frame} of run {fields.run}: {err}") from None


class WorldReader:
    """``world_from_serialized`` for a stream of one world's frames. The objects' names, ids,
    shapes and scales are read and checked with the first frame, and again whenever their
    bytes change; a frame in between costs one unpack and one range check per object. A frame
    whose values the range check refuses goes through ``world_from_serialized`` for the
    reason, so worlds and errors are those of ``world_from_serialized``."""

    def __init__(self):
        self._layout: WorldLayout | None = None
        self._objects: tuple[ObjectState, ...] = ()
        self._applied = (None, None)  # the last applied fields read and their core value

    def read(self, data: bytes) -> WorldState:
        layout = self._layout
        if layout is None or not layout.fits(data):
            fields, layout = decode_world_layout(data)
            world = _checked_world(fields)
            self._layout, self._objects = layout, world.objects
            return world
        sec, nanosec, frame, run, rows, applied = layout.frame_values(data)
        objects = []
        for obj, row in zip(self._objects, rows, strict=True):
            x, y, _, qx, qy, qz, qw, vx, vy, _, _, _, wz = row
            # the values object_from_fields checks, but the scale (checked with the layout)
            if not motion_within_bounds(x, y, vx, vy, wz):
                return world_from_serialized(data)
            try:
                yaw = quaternion_to_yaw(qx, qy, qz, qw)
            except InvalidMessageError:
                return world_from_serialized(data)
            objects.append(obj.with_motion(x, y, yaw, vx, vy, wz))
        if applied != self._applied[0]:  # most frames of a run repeat the action before them
            try:
                self._applied = (applied, applied_from_fields(applied))
            except InvalidMessageError:
                return world_from_serialized(data)
        return WorldState(frame=frame, objects=tuple(objects), run=run,
                          time=float(sec) + 1e-9 * float(nanosec), applied=self._applied[1])


def action_from_msg(msg) -> Action:
    """A ``pushlearn_msgs/ActuatorCommand`` as a core ``Action`` (velocity in m/s)."""
    cmd = int(msg.cmd)
    if cmd not in KNOWN_COMMANDS:
        raise InvalidMessageError(f"unknown actuator command {cmd} (known: {KNOWN_COMMANDS})")
    return Action(vx=_checked(msg.direction.x, "direction.x", COMMAND_VELOCITY),
                  vy=_checked(msg.direction.y, "direction.y", COMMAND_VELOCITY), cmd=cmd)


def _set_stamp(header, time: float, frame_id: str):
    header.stamp.sec, header.stamp.nanosec = stamp_parts(time)
    header.frame_id = frame_id


def resting_height(obj: ObjectState) -> float:
    """z of an object's centre resting on the table: half a box's height, a sphere's radius."""
    return float(obj.scale[2] / 2.0 if obj.shape == SHAPE_BOX else obj.scale[0])


def world_to_msg(world: WorldState, frame_id: str = "world"):
    """A core ``WorldState`` (e.g. a prediction) as a ``pushlearn_msgs/WorldState``."""
    from pushlearn_msgs.msg import ModelState
    from pushlearn_msgs.msg import WorldState as WorldStateMsg

    msg = WorldStateMsg()
    _set_stamp(msg.header, world.time, frame_id)
    msg.frame = int(world.frame)
    msg.run = int(world.run)
    for obj in world.objects:
        model = ModelState()
        model.name = obj.name
        model.id = int(obj.id)
        model.is_static = bool(obj.is_static)
        model.shape = int(obj.shape)
        model.scale.x, model.scale.y, model.scale.z = (float(s) for s in obj.scale)
        model.pose.position.x = float(obj.x)
        model.pose.position.y = float(obj.y)
        model.pose.position.z = resting_height(obj)
        q = yaw_to_quaternion(obj.yaw)
        (model.pose.orientation.x, model.pose.orientation.y,
         model.pose.orientation.z, model.pose.orientation.w) = q
        model.lin_vel.x = float(obj.vx)
        model.lin_vel.y = float(obj.vy)
        model.ang_vel.z = float(obj.wz)
        msg.models.append(model)
    applied = _applied_fields(world)
    msg.applied_status, msg.applied_cmd = applied.status, applied.cmd
    msg.applied_velocity.x, msg.applied_velocity.y = applied.vx, applied.vy
    return msg


def _applied_fields(world: WorldState) -> AppliedFields:
    """The applied-action fields of a core world state (APPLIED_UNKNOWN when it has none)."""
    applied = world.applied
    if applied is None:
        return NOT_REPORTED
    return AppliedFields(int(applied.status), int(applied.action.cmd),
                         float(applied.action.vx), float(applied.action.vy))


class WorldSerializer:
    """The bytes of ``world_to_msg(world)`` without building the message: the layout of the
    objects (names, ids, shapes, scales) is kept from one world to the next and only laid
    out again when it changes."""

    def __init__(self, frame_id: str = "world"):
        self.frame_id = frame_id
        self._layout = None
        self._encoder = None

    def serialize(self, world: WorldState) -> bytes:
        layout = tuple((o.name, o.id, o.is_static, o.shape, o.scale) for o in world.objects)
        if layout != self._layout:
            self._encoder = WorldStateEncoder(world.objects, frame_id=self.frame_id)
            self._layout = layout
        rows = [(o.x, o.y, resting_height(o), *yaw_to_quaternion(o.yaw), o.vx, o.vy, 0.0,
                 0.0, 0.0, o.wz) for o in world.objects]
        return self._encoder.encode_rows(world.time, world.frame, world.run, rows,
                                         applied=_applied_fields(world))


def action_to_msg(action: Action, frame: int = 0, time: float = 0.0):
    """A core ``Action`` as a ``pushlearn_msgs/ActuatorCommand`` answering ``frame``."""
    from pushlearn_msgs.msg import ActuatorCommand

    msg = ActuatorCommand()
    _set_stamp(msg.header, time, "world")
    msg.cmd = int(action.cmd)
    msg.direction.x = float(action.vx)
    msg.direction.y = float(action.vy)
    msg.frame = int(frame)
    return msg


def serialize_action(action: Action, frame: int = 0, time: float = 0.0) -> bytes:
    """The bytes of ``action_to_msg(action, frame, time)``."""
    return encode_actuator_command(int(action.cmd), float(action.vx), float(action.vy),
                                   int(frame), time)
