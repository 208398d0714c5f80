"""Input checks the learners share: a vector of finite floats of the expected length."""

from __future__ import annotations

import math

import numpy as np


def finite_vector(values, length: int | None, what: str) -> np.ndarray:
    """``values`` as a 1-D float array of ``length`` entries (any length if None); a
    ValueError naming ``what`` when it has another shape or an entry that is not finite."""
    array = np.asarray(values, dtype=float)
    if array.ndim != 1 or (length is not None and len(array) != length):
        raise ValueError(f"{what} must be a 1-D array of length {length}, got shape "
                         f"{array.shape}")
    if not math.isfinite(np.add.reduce(array)):
        raise ValueError(f"{what} must be finite, got {array}")
    return array
