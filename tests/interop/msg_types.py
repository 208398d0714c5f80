"""Cyclone DDS Python types of ROS 2 messages, built at run time from the installed `.msg`
files (pushlearn_bag.definitions finds them), as a non-ROS DDS participant would build them.

ROS 2 maps ``pkg/msg/Type`` to the DDS struct ``pkg::msg::dds_::Type_`` on topic
``rt/<name>`` (rmw naming); the fields are the `.msg` fields in order, with constants left
out. Supported: the primitive types, strings, nested messages, unbounded (``T[]``), bounded
(``T[<=N]``) and fixed (``T[N]``) arrays, bounded strings; a ``wstring`` field is refused.
"""

from __future__ import annotations

import re
from functools import cache

from cyclonedds.idl import IdlStruct, make_idl_struct
from cyclonedds.idl import types as idl
from pushlearn_bag.definitions import definition_text, split_type_name

PRIMITIVES = {
    "bool": bool, "byte": idl.byte, "char": idl.uint8, "float32": idl.float32,
    "float64": idl.float64, "int8": idl.int8, "uint8": idl.uint8, "int16": idl.int16,
    "uint16": idl.uint16, "int32": idl.int32, "uint32": idl.uint32, "int64": idl.int64,
    "uint64": idl.uint64, "string": str,
}
# type (with an optional string bound and array suffix), then the field name; a constant has
# '=' after the name, a default value follows it after whitespace.
_FIELD = re.compile(r"^(?P<type>[A-Za-z0-9_/]+)(?:<=(?P<str_bound>\d+))?"
                    r"(?:\[(?P<array>(?:<=)?\d*)\])?\s+(?P<name>[A-Za-z][A-Za-z0-9_]*)"
                    r"\s*(?P<rest>.*)$")


def dds_type_name(type_name: str) -> str:
    """'pkg/msg/Type' (or 'pkg/Type') -> 'pkg::msg::dds_::Type_'."""
    package, namespace, name = split_type_name(type_name)
    return f"{package}::{namespace}::dds_::{name}_"


def fields_of(text: str):
    """(type, string bound, array suffix, name) of every field of a `.msg` text, in order."""
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        match = _FIELD.match(line)
        if match is None:
            raise ValueError(f"cannot parse field line {line!r}")
        if match["rest"].startswith("="):
            continue  # a constant
        yield match["type"], match["str_bound"], match["array"], match["name"]


def _element_type(field_type: str, str_bound: str | None, package: str):
    if field_type == "wstring":
        raise ValueError("wstring fields are not supported")
    if field_type == "string" and str_bound:
        return idl.bounded_str[int(str_bound)]
    if field_type in PRIMITIVES:
        return PRIMITIVES[field_type]
    nested = field_type if "/" in field_type else f"{package}/{field_type}"
    if nested.count("/") == 1:
        nested = nested.replace("/", "/msg/")
    return idl_struct(nested)


@cache
def idl_struct(type_name: str) -> type[IdlStruct]:
    """The Cyclone DDS struct of a ROS 2 message type ('pkg/msg/Type')."""
    package, _, name = split_type_name(type_name)
    fields = {}
    for field_type, str_bound, array, field_name in fields_of(definition_text(type_name)):
        element = _element_type(field_type, str_bound, package)
        if array is None:
            fields[field_name] = element
        elif array == "":
            fields[field_name] = idl.sequence[element]
        elif array.startswith("<="):
            fields[field_name] = idl.sequence[element, int(array[2:])]
        else:
            fields[field_name] = idl.array[element, int(array)]
    return make_idl_struct(f"{name}_", dds_type_name(type_name), fields)
