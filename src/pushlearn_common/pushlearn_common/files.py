"""Writing a user's file without ever leaving it half-written (pure Python)."""

from __future__ import annotations

import os
from pathlib import Path


def write_atomically(path, data: bytes, tmp_name: str | None = None) -> Path:
    """Write ``data`` to ``path`` through a temporary file beside it (flushed to disk, then
    renamed over ``path``). On any failure (a full disk, a signal) the temporary file is
    removed, ``path`` keeps what it held, and the error propagates."""
    path = Path(path)
    tmp = path.with_name(tmp_name or f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path
