"""Exact comparison of model state dicts (the reliability tests' "same model")."""

import math

import numpy as np


def assert_same_state(a, b, where="state"):
    """``a`` and ``b`` (state dicts: dicts, lists, arrays, numbers) are identical."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), where
        for key in a:
            assert_same_state(a[key], b[key], f"{where}.{key}")
    elif isinstance(a, list | tuple):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same_state(x, y, f"{where}[{i}]")
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and np.array_equal(a, b, equal_nan=True), where
    elif isinstance(a, float) and math.isnan(a):
        assert isinstance(b, float) and math.isnan(b), where
    else:
        assert a == b, where


def states_differ(a, b) -> bool:
    try:
        assert_same_state(a, b)
    except AssertionError:
        return True
    return False
