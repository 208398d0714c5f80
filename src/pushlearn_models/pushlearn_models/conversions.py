"""The one place where ROS messages become core values and back.

``pushlearn_msgs/WorldState`` -> ``core.state.WorldState`` (planar: x, y, yaw and their
velocities, thesis §4.1.1, Table 4.1), ``pushlearn_msgs/ActuatorCommand`` ->
``core.state.Action`` (§4.1.2), and a core world state -> message for publishing
predictions. Used by the model node and by the offline bag replay, so both see a frame the
same way. Frames that no model should learn from (NaN/inf, duplicate ids, unknown shapes,
absurd coordinates) raise ``InvalidMessageError`` with the reason.
"""

from __future__ import annotations

import math

from pushlearn_models.core.state import (
    SHAPE_BOX,
    SHAPE_SPHERE,
    Action,
    ObjectState,
    WorldState,
)

KNOWN_SHAPES = (SHAPE_SPHERE, SHAPE_BOX)
# ActuatorCommand: NOTHING, MOVE, GRAB, RELEASE.
KNOWN_COMMANDS = (0, 1, 2, 3)
# Anything farther than this from the origin (m), faster (m/s, rad/s) or larger (m) is not a
# table-top world but a corrupted frame.
MAX_ABS_VALUE = 1000.0


class InvalidMessageError(ValueError):
    """A message that must not reach a model; the text says why."""


def _finite(value, what: str, limit: float = MAX_ABS_VALUE) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise InvalidMessageError(f"{what} is {value}")
    if abs(value) > limit:
        raise InvalidMessageError(f"{what} = {value:g} is beyond ±{limit:g}")
    return value


def quaternion_to_yaw(x: float, y: float, z: float, w: float) -> float:
    """Rotation about z of the quaternion (x, y, z, w), in (-pi, pi] (REP-103, ZYX order)."""
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not math.isfinite(norm) or norm < 1e-9:
        raise InvalidMessageError(f"orientation quaternion ({x}, {y}, {z}, {w}) is not a rotation")
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def yaw_to_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a pure rotation by ``yaw`` about z."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def object_from_msg(model) -> ObjectState:
    """A ``pushlearn_msgs/ModelState`` as a core ``ObjectState``."""
    name = str(model.name)
    if not name:
        raise InvalidMessageError("object without a name")
    shape = int(model.shape)
    if shape not in KNOWN_SHAPES:
        raise InvalidMessageError(f"object '{name}' has unknown shape {shape} "
                                  f"(known: {KNOWN_SHAPES})")
    scale = tuple(_finite(getattr(model.scale, a), f"'{name}' scale.{a}") for a in "xyz")
    if shape == SHAPE_SPHERE:
        scale = (scale[0],) * 3
    if any(s <= 0.0 for s in (scale[:1] if shape == SHAPE_SPHERE else scale)):
        raise InvalidMessageError(f"object '{name}' has a non-positive size {scale}")
    pose = model.pose
    q = pose.orientation
    quat = [_finite(getattr(q, a), f"'{name}' orientation.{a}") for a in "xyzw"]
    return ObjectState(
        name=name, id=int(model.id), shape=shape, scale=scale,
        x=_finite(pose.position.x, f"'{name}' position.x"),
        y=_finite(pose.position.y, f"'{name}' position.y"),
        yaw=quaternion_to_yaw(*quat),
        vx=_finite(model.lin_vel.x, f"'{name}' lin_vel.x"),
        vy=_finite(model.lin_vel.y, f"'{name}' lin_vel.y"),
        wz=_finite(model.ang_vel.z, f"'{name}' ang_vel.z"),
        is_static=bool(model.is_static),
    )


def world_from_msg(msg) -> WorldState:
    """A ``pushlearn_msgs/WorldState`` as a core ``WorldState`` (contacts are not used by the
    models). Raises ``InvalidMessageError`` for frames no model may learn from."""
    if len(msg.models) == 0:
        raise InvalidMessageError("world state without objects")
    objects = tuple(object_from_msg(m) for m in msg.models)
    ids = [o.id for o in objects]
    if len(set(ids)) != len(ids):
        dup = sorted({i for i in ids if ids.count(i) > 1})
        raise InvalidMessageError(f"duplicate object ids {dup}")
    names = [o.name for o in objects]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise InvalidMessageError(f"duplicate object names {dup}")
    stamp = msg.header.stamp
    return WorldState(frame=int(msg.frame), objects=objects, run=int(msg.run),
                      time=float(stamp.sec) + 1e-9 * float(stamp.nanosec))


def action_from_msg(msg) -> Action:
    """A ``pushlearn_msgs/ActuatorCommand`` as a core ``Action`` (velocity in m/s)."""
    cmd = int(msg.cmd)
    if cmd not in KNOWN_COMMANDS:
        raise InvalidMessageError(f"unknown actuator command {cmd} (known: {KNOWN_COMMANDS})")
    return Action(vx=_finite(msg.direction.x, "direction.x"),
                  vy=_finite(msg.direction.y, "direction.y"), cmd=cmd)


def _set_stamp(header, time: float, frame_id: str):
    sec = math.floor(time)
    header.stamp.sec = int(sec)
    header.stamp.nanosec = min(int(round((time - sec) * 1e9)), 999_999_999)
    header.frame_id = frame_id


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
        # Resting on the table: a box's centre is half its height up, a sphere's its radius.
        model.pose.position.z = float(obj.scale[2] / 2.0 if obj.shape == SHAPE_BOX
                                      else obj.scale[0])
        q = yaw_to_quaternion(obj.yaw)
        (model.pose.orientation.x, model.pose.orientation.y,
         model.pose.orientation.z, model.pose.orientation.w) = q
        model.lin_vel.x = float(obj.vx)
        model.lin_vel.y = float(obj.vy)
        model.ang_vel.z = float(obj.wz)
        msg.models.append(model)
    return msg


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
