"""(run, frame) of a serialised pushlearn_msgs/WorldState, read from its CDR bytes without
deserialising it (the recorder does it for every world state, the offline evaluation for
every recorded prediction)."""

import struct


def peek_run_frame(data: bytes) -> tuple[int, int] | None:
    """(run, frame) of a serialised pushlearn_msgs/WorldState: little-endian CDR, header
    (stamp, frame_id), then uint64 frame, uint32 run. None for anything else (big-endian
    CDR, a buffer too short)."""
    if len(data) < 16 or data[:2] != b"\x00\x01":
        return None
    (length,) = struct.unpack_from("<I", data, 12)
    position = 4 + -(-(12 + length) // 8) * 8  # frame_id ends at 16 + length; align 8
    if position + 12 > len(data):
        return None
    frame, run = struct.unpack_from("<QI", data, position)
    return run, frame
