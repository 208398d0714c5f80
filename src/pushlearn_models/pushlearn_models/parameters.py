"""Node parameters declared and checked at start: a wrong type or value is one clear error.

rclpy fixes a parameter's type from its default and answers an override of another type with
an ``InvalidParameterTypeException`` traceback from deep inside ``declare_parameter``.
``declare`` declares the parameter untyped, checks the type and the value itself and raises
``ParameterError`` naming the parameter, what it must be and, when the command line gives
parameter files, those files. Types stay strict as in ROS: a double is written with a decimal
point (``-p frame_budget:=1`` and ``test_offsets:=[0]`` are integers and refused, with a hint).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from rcl_interfaces.msg import ParameterDescriptor

UNTYPED = ParameterDescriptor(dynamic_typing=True)


class ParameterError(ValueError):
    """A parameter of the wrong type or value; the text names it (and the parameter files)."""


def parameter_files(argv: Sequence[str] | None = None) -> list[str]:
    """The files given with ``--params-file`` on the command line (``sys.argv`` by default)."""
    argv = sys.argv if argv is None else argv
    return [argv[i + 1] for i, arg in enumerate(argv[:-1]) if arg == "--params-file"]


def _where(name: str) -> str:
    files = parameter_files()
    return f"parameter {name}" + (f" (parameter files: {', '.join(files)})" if files else "")


def _scalar(value, kind: type):
    """``value`` when it is a ``kind`` (a bool is no integer), else None."""
    if isinstance(value, bool) != (kind is bool) or not isinstance(value, kind):
        return None
    return value


def convert(value, kind: type, is_list: bool):
    """``value`` as ``kind`` (or a list of them), None when it is not one."""
    if not is_list:
        return _scalar(value, kind)
    if isinstance(value, str | bytes) or not isinstance(value, Sequence | type(None)):
        return None
    items = [_scalar(item, kind) for item in value or []]
    return None if any(item is None for item in items) else items


TYPE_NAMES = {bool: ("a boolean", "booleans"), int: ("an integer", "integers"),
              float: ("a double (with a decimal point, e.g. 1.0)",
                      "doubles (with a decimal point, e.g. [0.0, 0.5])"),
              str: ("a string", "strings")}


def _describe(kind: type, is_list: bool) -> str:
    single, plural = TYPE_NAMES[kind]
    return f"a list of {plural}" if is_list else single


@dataclass(frozen=True)
class Requirement:
    """What a parameter's value must satisfy beyond its type, and how to say so."""

    test: Callable[[object], bool]
    text: str


NON_NEGATIVE = Requirement(lambda v: math.isfinite(v) and v >= 0, "finite and >= 0")
POSITIVE = Requirement(lambda v: math.isfinite(v) and v > 0, "finite and > 0")


def one_of(options: Sequence[str]) -> Requirement:
    """The value is one of ``options``."""
    return Requirement(lambda v: v in options, f"one of {', '.join(options)}")


def declare(node, name: str, default, kind: type | None = None,
            require: Requirement | None = None):
    """Declare ``name`` on ``node`` and return its value as ``kind`` (the default's type;
    give ``kind`` for an empty list default), checked against ``require``."""
    is_list = isinstance(default, list)
    if kind is None:
        kind = type(default[0]) if is_list and default else type(default)
    if kind not in TYPE_NAMES:
        raise TypeError(f"parameter {name}: unsupported kind {kind!r}")
    raw = node.declare_parameter(name, default if default != [] else None, UNTYPED).value
    value = convert(raw, kind, is_list)
    if value is None:
        raise ParameterError(f"{_where(name)} must be {_describe(kind, is_list)}, got {raw!r}")
    if require is not None and not require.test(value):
        raise ParameterError(f"{_where(name)} must be {require.text}, got {raw!r}")
    return value
