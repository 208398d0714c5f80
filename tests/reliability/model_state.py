"""Helpers of the reliability tests: exact comparison of model state dicts, and the path to
the node-test fixtures (``tests/nodes/graph_client.py``) so modules can name them in
``pytest_plugins``."""

import math
import sys
from pathlib import Path

import numpy as np

NODE_TESTS = Path(__file__).resolve().parents[1] / "nodes"
if str(NODE_TESTS) not in sys.path:
    sys.path.insert(0, str(NODE_TESTS))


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
