"""Recorded world states and actuator commands read straight from their serialised bytes.

The bag replay (``offline.runs_from_bag``) turns every recorded ``pushlearn_msgs/WorldState``
and ``ActuatorCommand`` into core values. ``rclpy.serialization.deserialize_message`` builds
a Python message object for every nested field (header, stamp, each pose, point, quaternion
and vector) and was most of the replay's time. The decoders here read the fields that
``conversions.world_from_msg`` and ``action_from_msg`` use straight from the little-endian
CDR bytes (4-byte encapsulation header, every primitive aligned to its size from the payload
start) into light stand-ins with the same attribute names, so the same conversions, with
their checks, make the same core values from them. Anything they do not read (another
encapsulation, a truncated message) gives None, and the caller deserialises it as before.
"""

from __future__ import annotations

import struct

from pushlearn_common.cdr import NOT_REPORTED, read_applied

_LITTLE_ENDIAN_CDR = b"\x00\x01"
_PAYLOAD = 4  # encapsulation header
_STAMP = struct.Struct("<iI")
_UINT32 = struct.Struct("<I")
_FRAME_RUN = struct.Struct("<QI")
_OBJECT_DOUBLES = struct.Struct("<16d")  # scale 3, position 3, orientation 4, velocities 3 + 3
_DIRECTION_FRAME = struct.Struct("<3dQ")


class Fields:
    """A message stand-in: the given fields as attributes."""

    def __init__(self, **fields):
        self.__dict__.update(fields)


def _aligned(position: int, size: int) -> int:
    return position + (-position % size)


def _string(data: bytes, position: int) -> tuple[str, int]:
    """(text, position after it) of the CDR string at payload ``position``."""
    position = _aligned(position, 4)
    (length,) = _UINT32.unpack_from(data, _PAYLOAD + position)
    start = _PAYLOAD + position + 4
    if length == 0 or start + length > len(data):
        raise ValueError("bad string length")
    return data[start:start + length - 1].decode("utf-8"), position + 4 + length


def _header(data: bytes):
    """(std_msgs/Header stand-in, payload position after it)."""
    sec, nanosec = _STAMP.unpack_from(data, _PAYLOAD)
    frame_id, position = _string(data, 8)
    return Fields(stamp=Fields(sec=sec, nanosec=nanosec), frame_id=frame_id), position


def decode_world_state(data: bytes):
    """A ``pushlearn_msgs/WorldState`` stand-in (header, frame, run, models, applied_status,
    applied_cmd, applied_velocity; no contacts) from its serialised bytes, or None. A message
    recorded before the applied action was part of WorldState ends after its contacts: its
    stand-in says APPLIED_UNKNOWN, as a message that does not fill the fields."""
    if data[:2] != _LITTLE_ENDIAN_CDR:
        return None
    try:
        header, position = _header(data)
        position = _aligned(position, 8)
        frame, run = _FRAME_RUN.unpack_from(data, _PAYLOAD + position)
        position += 12
        (count,) = _UINT32.unpack_from(data, _PAYLOAD + position)
        position += 4
        models = []
        for _ in range(count):
            name, position = _string(data, position)
            position = _aligned(position, 4)
            (object_id,) = _UINT32.unpack_from(data, _PAYLOAD + position)
            is_static, shape = data[_PAYLOAD + position + 4], data[_PAYLOAD + position + 5]
            position = _aligned(position + 6, 8)
            v = _OBJECT_DOUBLES.unpack_from(data, _PAYLOAD + position)
            position += _OBJECT_DOUBLES.size
            models.append(Fields(
                name=name, id=object_id, is_static=bool(is_static), shape=shape,
                scale=Fields(x=v[0], y=v[1], z=v[2]),
                pose=Fields(position=Fields(x=v[3], y=v[4], z=v[5]),
                            orientation=Fields(x=v[6], y=v[7], z=v[8], w=v[9])),
                lin_vel=Fields(x=v[10], y=v[11], z=v[12]),
                ang_vel=Fields(x=v[13], y=v[14], z=v[15])))
        applied = read_applied(data, _PAYLOAD + _aligned(position, 4)) or NOT_REPORTED
    except (struct.error, ValueError, IndexError):  # UnicodeDecodeError is a ValueError
        return None
    return Fields(header=header, frame=frame, run=run, models=models,
                  applied_status=applied.status, applied_cmd=applied.cmd,
                  applied_velocity=Fields(x=applied.vx, y=applied.vy, z=0.0))


def decode_actuator_command(data: bytes):
    """A ``pushlearn_msgs/ActuatorCommand`` stand-in (header, cmd, direction, frame) from its
    serialised bytes, or None."""
    if data[:2] != _LITTLE_ENDIAN_CDR:
        return None
    try:
        header, position = _header(data)
        cmd = data[_PAYLOAD + position]
        position = _aligned(position + 1, 8)
        x, y, z, frame = _DIRECTION_FRAME.unpack_from(data, _PAYLOAD + position)
    except (struct.error, ValueError, IndexError):
        return None
    return Fields(header=header, cmd=cmd, direction=Fields(x=x, y=y, z=z), frame=frame)
