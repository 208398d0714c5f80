"""Serialized (CDR) messages for publishing and reading without message objects.

Converting a Python WorldState message for publishing costs tens of microseconds per frame,
most of the lock-step budget of 1 ms. The world's layout is fixed by its objects, so
``WorldStateEncoder`` lays out the serialized message once (header, names, ids, shapes,
scales) and per frame only writes stamp, frame, run, the 13 doubles of pose and velocities
of each object, the contacts and the action applied to reach the frame (``AppliedFields``,
the last fields of the message). The bytes are the ROS 2 serialization
(``rclpy.serialization.serialize_message``) of the WorldState that
``conversions.WorldStateBuilder`` builds from the same snapshot: little-endian CDR with
the 4-byte encapsulation header, primitives aligned to their size from the payload start.
``decode_world_state`` reads such bytes back into plain tuples (what a model needs: no
contacts); a message recorded before the applied action was part of WorldState ends after
its contacts, and decodes with ``applied`` None. ``encode_actuator_command`` /
``decode_actuator_command`` do the same for the command that answers a frame.

No physics and no rclpy here: the simulator (pushlearn_sim), the model node and the tools
of pushlearn_models use this module alike.
"""

from __future__ import annotations

import struct
from typing import NamedTuple

import numpy as np

from pushlearn_common.applied_status import APPLIED_UNKNOWN

WORLD_FRAME = "world"
# ModelState.shape of the scenario's shape names (pushlearn_msgs/ModelState constants).
SHAPE_CODES = {"sphere": 0, "box": 1}
ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR, little endian
_HEADER = len(ENCAPSULATION)
_CDR_LE = ENCAPSULATION[:2]
_STAMP = struct.Struct("<iI")
_UINT32 = struct.Struct("<I")
_UINT64 = struct.Struct("<Q")
_VECTOR3 = struct.Struct("<3d")
_RUN_AND_COUNT = struct.Struct("<II")  # WorldState.run, length of WorldState.models
_CONTACT_VALUES = struct.Struct("<8d")  # position, normal, normal_force, distance
_DYNAMIC_DOUBLES = 13  # position 3, orientation 4, linear velocity 3, angular velocity 3
_DYNAMIC = struct.Struct(f"<{_DYNAMIC_DOUBLES}d")
_OBJECT_HEAD = struct.Struct("<I?B")  # id, is_static, shape (after the name)
_SCALE = _VECTOR3
_APPLIED_HEAD = struct.Struct("<BB")  # applied_status, applied_cmd (then applied_velocity)



class AppliedFields(NamedTuple):
    """WorldState.applied_status, applied_cmd and the planar applied_velocity (m/s)."""

    status: int
    cmd: int
    vx: float
    vy: float


NOT_REPORTED = AppliedFields(APPLIED_UNKNOWN, 0, 0.0, 0.0)


class CdrWriter:
    """Appends CDR primitives to a buffer, aligning each to its size from the payload start."""

    def __init__(self, buffer: bytearray | None = None):
        self.buffer = bytearray(ENCAPSULATION) if buffer is None else buffer

    def align(self, size: int):
        padding = -(len(self.buffer) - _HEADER) % size
        self.buffer += bytes(padding)

    def pack(self, fmt: struct.Struct, *values, alignment: int):
        self.align(alignment)
        offset = len(self.buffer)
        self.buffer += fmt.pack(*values)
        return offset

    def uint32(self, value: int) -> int:
        return self.pack(_UINT32, value, alignment=4)

    def string(self, text: str):
        data = text.encode("utf-8") + b"\x00"
        self.uint32(len(data))
        self.buffer += data


def checked_pose_decimals(pose_decimals: int | None) -> int | None:
    """``pose_decimals`` if it is None or an integer >= 0; ValueError otherwise."""
    if pose_decimals is not None and (isinstance(pose_decimals, bool)
                                      or not isinstance(pose_decimals, int)
                                      or pose_decimals < 0):
        raise ValueError(f"pose_decimals must be an integer >= 0 or None, got {pose_decimals!r}")
    return pose_decimals


def shape_code(shape: int | str) -> int:
    """ModelState.shape of a scenario shape name ('sphere', 'box') or of a code already."""
    return SHAPE_CODES[shape] if isinstance(shape, str) else int(shape)


def stamp_parts(seconds: float) -> tuple[int, int]:
    nanoseconds = int(round(seconds * 1e9))
    return nanoseconds // 1_000_000_000, nanoseconds % 1_000_000_000


def encode_clock(seconds: float) -> bytes:
    """Serialized rosgraph_msgs/Clock holding a simulated time in s."""
    return ENCAPSULATION + _STAMP.pack(*stamp_parts(seconds))


class WorldStateEncoder:
    """Serialized pushlearn_msgs/WorldState of every snapshot of one world.

    ``objects`` are the world's objects in message order, anything with ``name``, ``id``,
    ``is_static``, ``shape`` (scenario name or ModelState code) and ``scale``: the scenario's
    ObjectSpecs or a model's ObjectStates. ``pose_decimals`` rounds positions and
    orientations of snapshots as in WorldStateBuilder.
    """

    def __init__(self, objects, pose_decimals: int | None = None, frame_id: str = WORLD_FRAME):
        self.objects = objects
        self.pose_decimals = checked_pose_decimals(pose_decimals)
        writer = CdrWriter()
        self._stamp_at = writer.pack(_STAMP, 0, 0, alignment=4)
        writer.string(frame_id)
        self.frame_offset = writer.pack(_UINT64, 0, alignment=8)
        self._run_at = writer.uint32(0)
        writer.uint32(len(objects))
        self._rows_at = []
        for obj in objects:
            writer.string(obj.name)
            writer.uint32(obj.id)
            writer.buffer += bytes((int(bool(obj.is_static)), shape_code(obj.shape)))
            writer.pack(_VECTOR3, *obj.scale, alignment=8)
            self._rows_at.append(len(writer.buffer))
            writer.buffer += bytes(8 * _DYNAMIC_DOUBLES)
        self._template = writer.buffer

    def encode(self, snapshot, applied: AppliedFields = NOT_REPORTED) -> bytes:
        """The message of a ``pushlearn_sim.physics.WorldSnapshot`` (time, frame, run,
        objects, state rows, contacts) of this encoder's world, reached by ``applied``."""
        if snapshot.objects is not self.objects and snapshot.objects != self.objects:
            raise ValueError("snapshot comes from a world with other objects than this encoder")
        state = snapshot.state
        if self.pose_decimals is not None:
            state = state.copy()
            state[:, :7] = np.round(state[:, :7], self.pose_decimals)
        return self.encode_rows(snapshot.time, snapshot.frame, snapshot.run, state,
                                snapshot.contacts, applied)

    def encode_rows(self, seconds: float, frame: int, run: int, state, contacts=(),
                    applied: AppliedFields = NOT_REPORTED) -> bytes:
        """The message of one frame from its rows of 13 doubles per object (position,
        orientation quaternion x y z w, linear and angular velocity), unrounded: a numpy
        array (copied as one block) or a sequence of tuples (packed row by row)."""
        if len(state) != len(self._rows_at):
            raise ValueError(f"need {len(self._rows_at)} rows of {_DYNAMIC_DOUBLES} doubles, "
                             f"got {len(state)}")
        buffer = bytearray(self._template)
        _STAMP.pack_into(buffer, self._stamp_at, *stamp_parts(seconds))
        _UINT64.pack_into(buffer, self.frame_offset, frame)
        _UINT32.pack_into(buffer, self._run_at, run)
        if isinstance(state, np.ndarray):
            data = state.astype("<f8", copy=False).tobytes()
            row = 8 * _DYNAMIC_DOUBLES
            if len(data) != row * len(self._rows_at):
                raise ValueError(f"need rows of {_DYNAMIC_DOUBLES} doubles, got {state.shape}")
            for i, offset in enumerate(self._rows_at):
                buffer[offset:offset + row] = data[i * row:(i + 1) * row]
        else:
            for offset, values in zip(self._rows_at, state, strict=True):
                _DYNAMIC.pack_into(buffer, offset, *values)
        writer = CdrWriter(buffer)
        writer.uint32(len(contacts))
        for contact in contacts:
            writer.string(contact.object_a)
            writer.string(contact.object_b)
            writer.pack(_CONTACT_VALUES, *contact.position, *contact.normal,
                        contact.normal_force, contact.distance, alignment=8)
        writer.buffer += _APPLIED_HEAD.pack(applied.status, applied.cmd)
        writer.pack(_VECTOR3, applied.vx, applied.vy, 0.0, alignment=8)
        return bytes(buffer)


class ObjectFields(NamedTuple):
    """One ModelState as read from a serialized WorldState (SI units, REP-103)."""

    name: str
    id: int
    is_static: bool
    shape: int
    scale: tuple[float, float, float]
    dynamics: tuple[float, ...]  # position 3, orientation x y z w, linear 3, angular 3


class WorldFields(NamedTuple):
    """A serialized WorldState without its contacts; ``applied`` is None for a message of
    the format before the applied action (it ends after the contacts)."""

    sec: int
    nanosec: int
    frame: int
    run: int
    models: tuple[ObjectFields, ...]
    applied: AppliedFields | None = None


class _Reader:
    """Reads CDR primitives of a little-endian message, aligned from the payload start."""

    def __init__(self, data: bytes):
        if len(data) < 12 or data[:2] != _CDR_LE:
            raise ValueError("not a little-endian CDR message")
        self.data, self.at = data, _HEADER

    def align(self, alignment: int) -> int:
        """Skip the padding before a primitive of ``alignment`` bytes; its offset."""
        self.at += -(self.at - _HEADER) % alignment
        return self.at

    def unpack(self, fmt: struct.Struct, alignment: int) -> tuple:
        self.align(alignment)
        if self.at + fmt.size > len(self.data):
            raise ValueError("truncated message")
        values = fmt.unpack_from(self.data, self.at)
        self.at += fmt.size
        return values

    def string(self) -> str:
        (length,) = self.unpack(_UINT32, 4)
        end = self.at + length
        if length < 1 or end > len(self.data) or self.data[end - 1] != 0:
            raise ValueError("malformed string")
        text = self.data[self.at:end - 1].decode("utf-8")
        self.at = end
        return text


def read_applied(data: bytes, contacts_at: int) -> AppliedFields | None:
    """The applied action of a serialized WorldState whose sequence of contacts begins (with
    its length) at byte ``contacts_at``; None when the message ends after the contacts (the
    format before the applied action). ValueError for a truncated message. (Offsets are
    stepped over by hand: this runs for every frame the model node reads.)"""
    try:
        (count,) = _UINT32.unpack_from(data, contacts_at)
        at = contacts_at + _UINT32.size
        for _ in range(count):  # object_a, object_b, then 8 doubles aligned to 8
            at += -(at - _HEADER) % 4
            at += _UINT32.size + _UINT32.unpack_from(data, at)[0]
            at += -(at - _HEADER) % 4
            at += _UINT32.size + _UINT32.unpack_from(data, at)[0]
            at += -(at - _HEADER) % 8 + _CONTACT_VALUES.size
    except struct.error:
        raise ValueError("truncated contacts") from None
    if at > len(data):
        raise ValueError("truncated contacts")
    if at + _APPLIED_HEAD.size > len(data):
        return None
    velocity_at = at + _APPLIED_HEAD.size
    velocity_at += -(velocity_at - _HEADER) % 8
    if velocity_at + _VECTOR3.size > len(data):
        raise ValueError("truncated message")
    vx, vy, _ = _VECTOR3.unpack_from(data, velocity_at)
    return AppliedFields(data[at], data[at + 1], vx, vy)


def _read_head(reader: _Reader) -> tuple[int, int, int, int, int]:
    """Stamp (sec, nanosec), frame, run and object count of a WorldState."""
    sec, nanosec = reader.unpack(_STAMP, 4)
    reader.string()  # header.frame_id
    (frame,) = reader.unpack(_UINT64, 8)
    run, count = reader.unpack(_RUN_AND_COUNT, 4)
    return sec, nanosec, frame, run, count


def frame_and_run(data: bytes) -> tuple[int, int]:
    """(frame, run) of a serialized pushlearn_msgs/WorldState, read from its head alone.
    Raises ValueError for anything but a little-endian CDR message."""
    _, _, frame, run, _ = _read_head(_Reader(data))
    return frame, run


class WorldLayout(NamedTuple):
    """Where the serialized WorldStates of one world keep what changes from frame to frame,
    and the bytes that all of them repeat: encapsulation, frame id, object count and each
    object's name, id, is_static, shape and scale (padding left out: rclpy's serializer
    leaves it uninitialised)."""

    repeated: tuple[tuple[int, bytes], ...]  # (offset, bytes)
    frame_at: int
    run_at: int
    dynamics_at: tuple[int, ...]  # each object's 13 doubles
    size: int  # bytes up to and with the length of the contacts

    def fits(self, data: bytes) -> bool:
        """Whether ``data`` is a complete WorldState of this layout."""
        return len(data) >= self.size and all(
            data[at:at + len(repeated)] == repeated for at, repeated in self.repeated)

    def frame_values(self, data: bytes) -> tuple[int, int, int, int, tuple[tuple, ...],
                                                AppliedFields | None]:
        """(sec, nanosec, frame, run, each object's 13 doubles, applied action or None) of
        a WorldState that fits."""
        sec, nanosec = _STAMP.unpack_from(data, _HEADER)
        (frame,) = _UINT64.unpack_from(data, self.frame_at)
        (run,) = _UINT32.unpack_from(data, self.run_at)
        return sec, nanosec, frame, run, tuple(_DYNAMIC.unpack_from(data, at)
                                               for at in self.dynamics_at), \
            read_applied(data, self.size - _UINT32.size)


def decode_world_layout(data: bytes) -> tuple[WorldFields, WorldLayout]:
    """``decode_world_state`` and the layout of the message."""
    reader = _Reader(data)
    sec, nanosec, frame, run, count = _read_head(reader)
    frame_id_at = _HEADER + _STAMP.size
    frame_id_end = frame_id_at + _UINT32.size + _UINT32.unpack_from(data, frame_id_at)[0]
    run_at = reader.at - _RUN_AND_COUNT.size
    repeated = [(0, data[:2]), (frame_id_at, data[frame_id_at:frame_id_end]),
                (run_at + 4, data[run_at + 4:reader.at])]
    if count * (4 + 1 + _OBJECT_HEAD.size + 8 * 16) > len(data):
        raise ValueError(f"{count} objects cannot fit into {len(data)} bytes")
    models, dynamics_at = [], []
    for _ in range(count):
        name_at = reader.align(4)
        name = reader.string()
        object_id, is_static, shape = reader.unpack(_OBJECT_HEAD, 4)
        repeated.append((name_at, data[name_at:reader.at]))
        scale = reader.unpack(_SCALE, 8)
        repeated.append((reader.at - _SCALE.size, data[reader.at - _SCALE.size:reader.at]))
        dynamics_at.append(reader.at)
        models.append(ObjectFields(name, object_id, is_static, shape, scale,
                                   reader.unpack(_DYNAMIC, 8)))
    contacts_at = reader.align(4)
    reader.unpack(_UINT32, 4)  # contacts: the sequence must at least have its length
    layout = WorldLayout(tuple(repeated), run_at - _UINT64.size, run_at, tuple(dynamics_at),
                         reader.at)
    return WorldFields(sec, nanosec, frame, run, tuple(models),
                       read_applied(data, contacts_at)), layout


def decode_world_state(data: bytes) -> WorldFields:
    """Stamp, frame, run, objects and applied action (None: not in the message) of a
    serialized pushlearn_msgs/WorldState; contacts are skipped. Raises ValueError for
    anything but a complete little-endian CDR message (values are not checked: that is the
    reader's business)."""
    return decode_world_layout(data)[0]


_COMMAND_TAIL = struct.Struct("<3dQ")  # direction, frame


def encode_actuator_command(cmd: int, vx: float, vy: float, frame: int, seconds: float,
                            frame_id: str = WORLD_FRAME) -> bytes:
    """Serialized pushlearn_msgs/ActuatorCommand: ``cmd`` with planar velocity (vx, vy) m/s
    answering ``frame``, stamped with the frame's time ``seconds``."""
    writer = CdrWriter()
    writer.pack(_STAMP, *stamp_parts(seconds), alignment=4)
    writer.string(frame_id)
    writer.buffer.append(cmd)
    writer.pack(_COMMAND_TAIL, vx, vy, 0.0, frame, alignment=8)
    return bytes(writer.buffer)


def decode_actuator_command(data: bytes) -> tuple[int, float, float, int]:
    """(cmd, direction.x, direction.y, frame) of a serialized pushlearn_msgs/ActuatorCommand.

    Raises ValueError for anything but a complete little-endian CDR message.
    """
    if len(data) < 16 or data[:2] != _CDR_LE:
        raise ValueError("not a little-endian CDR message")
    (length,) = _UINT32.unpack_from(data, 12)
    cmd_at = 16 + length
    tail_at = cmd_at + 1 + (-(cmd_at + 1 - _HEADER) % 8)
    if length < 1 or tail_at + _COMMAND_TAIL.size > len(data):
        raise ValueError("truncated ActuatorCommand")
    vx, vy, _, frame = _COMMAND_TAIL.unpack_from(data, tail_at)
    return data[cmd_at], vx, vy, frame
