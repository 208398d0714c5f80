"""Serialized (CDR) world states and clock messages for publishing without message objects.

Converting a Python WorldState message for publishing costs tens of microseconds per frame,
most of the lock-step budget of 1 ms. The world's layout is fixed by its scenario, so
``WorldStateEncoder`` lays out the serialized message once (header, names, ids, shapes,
scales) and per frame only writes stamp, frame, run, the 13 doubles of pose and velocities
of each object, and the contacts. The bytes are the ROS 2 serialization
(``rclpy.serialization.serialize_message``) of the WorldState that
``conversions.WorldStateBuilder`` builds from the same snapshot: little-endian CDR with
the 4-byte encapsulation header, primitives aligned to their size from the payload start.
"""

from __future__ import annotations

import struct

import numpy as np

from .conversions import WORLD_FRAME, checked_pose_decimals, model_state
from .physics import ObjectSpec, WorldSnapshot

ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR, little endian
_HEADER = len(ENCAPSULATION)
_STAMP = struct.Struct("<iI")
_UINT32 = struct.Struct("<I")
_UINT64 = struct.Struct("<Q")
_VECTOR3 = struct.Struct("<3d")
_CONTACT_VALUES = struct.Struct("<8d")  # position, normal, normal_force, distance
_DYNAMIC_DOUBLES = 13  # position 3, orientation 4, linear velocity 3, angular velocity 3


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


def stamp_parts(seconds: float) -> tuple[int, int]:
    nanoseconds = int(round(seconds * 1e9))
    return nanoseconds // 1_000_000_000, nanoseconds % 1_000_000_000


def encode_clock(seconds: float) -> bytes:
    """Serialized rosgraph_msgs/Clock holding a simulated time in s."""
    return ENCAPSULATION + _STAMP.pack(*stamp_parts(seconds))


class WorldStateEncoder:
    """Serialized pushlearn_msgs/WorldState of every snapshot of one world.

    ``pose_decimals`` rounds positions and orientations as in WorldStateBuilder.
    """

    def __init__(self, objects: tuple[ObjectSpec, ...], pose_decimals: int | None = None,
                 frame_id: str = WORLD_FRAME):
        self.objects = objects
        self.pose_decimals = checked_pose_decimals(pose_decimals)
        writer = CdrWriter()
        self._stamp_at = writer.pack(_STAMP, 0, 0, alignment=4)
        writer.string(frame_id)
        self.frame_offset = writer.pack(_UINT64, 0, alignment=8)
        self._run_at = writer.uint32(0)
        writer.uint32(len(objects))
        self._rows_at = []
        for spec in objects:
            state = model_state(spec)
            writer.string(state.name)
            writer.uint32(state.id)
            writer.buffer += bytes((int(state.is_static), state.shape))
            writer.pack(_VECTOR3, *spec.scale, alignment=8)
            self._rows_at.append(len(writer.buffer))
            writer.buffer += bytes(8 * _DYNAMIC_DOUBLES)
        self._template = writer.buffer

    def encode(self, snapshot: WorldSnapshot) -> bytes:
        if snapshot.objects is not self.objects and snapshot.objects != self.objects:
            raise ValueError("snapshot comes from a world with other objects than this encoder")
        buffer = bytearray(self._template)
        _STAMP.pack_into(buffer, self._stamp_at, *stamp_parts(snapshot.time))
        _UINT64.pack_into(buffer, self.frame_offset, snapshot.frame)
        _UINT32.pack_into(buffer, self._run_at, snapshot.run)
        state = snapshot.state
        if self.pose_decimals is not None:
            state = state.copy()
            state[:, :7] = np.round(state[:, :7], self.pose_decimals)
        data = state.astype("<f8", copy=False).tobytes()
        row = 8 * _DYNAMIC_DOUBLES
        for i, offset in enumerate(self._rows_at):
            buffer[offset:offset + row] = data[i * row:(i + 1) * row]
        writer = CdrWriter(buffer)
        writer.uint32(len(snapshot.contacts))
        for contact in snapshot.contacts:
            writer.string(contact.object_a)
            writer.string(contact.object_b)
            writer.pack(_CONTACT_VALUES, *contact.position, *contact.normal,
                        contact.normal_force, contact.distance, alignment=8)
        return bytes(buffer)


_COMMAND_TAIL = struct.Struct("<3dQ")  # direction, frame
_CDR_LE = b"\x00\x01"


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
