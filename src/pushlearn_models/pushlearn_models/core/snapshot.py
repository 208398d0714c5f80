"""Versioned, atomic snapshots of a model's state dict (issue 4, "Snapshots").

A snapshot is a NumPy ``.npz`` archive (no pickle): member ``header`` holds UTF-8 JSON
``{"format", "version", "model_type", "state"}`` where every array of the state is replaced
by ``{"__array__": "<member name>"}``; the arrays are the other members. The zip's CRCs
detect corrupted members. The file is written to a temporary sibling, flushed, fsynced and
moved into place with ``os.replace``, so a reader never sees a half-written snapshot.

State dicts may hold dicts with string keys, lists/tuples (loaded as lists), strings,
booleans, None, Python/NumPy numbers and NumPy arrays of numbers or booleans.
"""

from __future__ import annotations

import io
import json
import zipfile
import zlib
from pathlib import Path

import numpy as np
from pushlearn_common.files import write_atomically

FORMAT = "pushlearn-snapshot"
VERSION = 1
_HEADER = "header"


class SnapshotError(RuntimeError):
    """A snapshot cannot be written or read (corrupt, other version, other model type)."""


def _encode(value, arrays: dict, where: str):
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biuf":
            raise SnapshotError(f"{where}: arrays of dtype {value.dtype} cannot be saved")
        name = f"a{len(arrays)}"
        arrays[name] = value
        return {"__array__": name}
    if isinstance(value, dict):
        for key in value:
            if not isinstance(key, str):
                raise SnapshotError(f"{where}: dict keys must be strings, got {key!r}")
        if "__array__" in value:
            raise SnapshotError(f"{where}: the key '__array__' is reserved")
        return {key: _encode(item, arrays, f"{where}.{key}") for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_encode(item, arrays, f"{where}[{i}]") for i, item in enumerate(value)]
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, bool | int | float | str):
        return value
    raise SnapshotError(f"{where}: values of type {type(value).__name__} cannot be saved")


def _decode(value, arrays):
    if isinstance(value, dict):
        if set(value) == {"__array__"}:
            return arrays[value["__array__"]]
        return {key: _decode(item, arrays) for key, item in value.items()}
    if isinstance(value, list):
        return [_decode(item, arrays) for item in value]
    return value


def save_snapshot(path, model_type: str, state: dict) -> Path:
    """Write ``state`` (a model's state dict) for ``model_type`` atomically to ``path``."""
    if not isinstance(model_type, str) or not model_type:
        raise SnapshotError(f"model_type must be a non-empty string, got {model_type!r}")
    if not isinstance(state, dict):
        raise SnapshotError(f"state must be a dict, got {type(state).__name__}")
    path = Path(path)
    arrays: dict[str, np.ndarray] = {}
    header = {"format": FORMAT, "version": VERSION, "model_type": model_type,
              "state": _encode(state, arrays, "state")}
    buffer = io.BytesIO()
    header_bytes = np.frombuffer(json.dumps(header).encode("utf-8"), dtype=np.uint8)
    np.savez_compressed(buffer, **{_HEADER: header_bytes}, **arrays)
    try:
        write_atomically(path, buffer.getvalue())
    except OSError as err:
        raise SnapshotError(f"cannot write snapshot {path}: {err}") from err
    return path


def load_snapshot(path, expected_type: str) -> dict:
    """The state dict saved in ``path``; ``SnapshotError`` if the file is missing,
    truncated or corrupt, of another format version, or of another model type."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as archive:
            if _HEADER not in archive.files:
                raise SnapshotError(f"{path} is not a pushlearn snapshot (no header)")
            header = json.loads(archive[_HEADER].tobytes().decode("utf-8"))
            arrays = {name: archive[name] for name in archive.files if name != _HEADER}
    except SnapshotError:
        raise
    except FileNotFoundError as err:
        raise SnapshotError(f"snapshot {path} does not exist") from err
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile,
            UnicodeDecodeError, zlib.error) as err:
        raise SnapshotError(f"{path} is not a readable pushlearn snapshot (truncated or "
                            f"corrupt): {err}") from err
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise SnapshotError(f"{path} is not a pushlearn snapshot")
    if header.get("version") != VERSION:
        raise SnapshotError(f"{path} has snapshot format version {header.get('version')!r}; "
                            f"this pushlearn reads version {VERSION}")
    if header.get("model_type") != expected_type:
        raise SnapshotError(f"{path} holds a '{header.get('model_type')}' model, expected "
                            f"'{expected_type}'")
    try:
        return _decode(header["state"], arrays)
    except (KeyError, TypeError) as err:
        raise SnapshotError(f"{path} refers to a missing array: {err}") from err
