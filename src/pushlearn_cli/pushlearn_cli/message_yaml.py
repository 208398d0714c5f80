"""ROS message <-> YAML conversion shared by `topic echo`, `topic pub`, `service call` and
`action send_goal`.

The output matches ros2cli Jazzy (rosidl_runtime_py.convert): fields in .msg order, block
style, PyYAML's quoting of strings, `bytes` as strings of code points, arrays as lists,
`--no-arr` abbreviations such as ``<sequence type: pushlearn_msgs/msg/ModelState, length: 2>``.
The fields come from the generated classes' own introspection
(``get_fields_and_field_types()`` and ``SLOT_TYPES``), so constants are never part of it.
"""

import array
import importlib
import sys
from functools import partial

import numpy
import yaml
from rosidl_parser import definition


class MessageYamlError(ValueError):
    """A YAML text or value that does not fit the message type it is meant for."""


def is_message(value):
    """True for instances of generated ROS message classes."""
    return hasattr(type(value), "get_fields_and_field_types") and hasattr(value, "SLOT_TYPES")


def message_fields(message):
    """(field name, rosidl_parser slot type) pairs of a message, in .msg order."""
    return list(zip(message.get_fields_and_field_types(), message.SLOT_TYPES, strict=True))


def _type_name(value_type):
    if isinstance(value_type, definition.BasicType):
        return value_type.typename
    if isinstance(value_type, definition.AbstractString):
        return "string"
    if isinstance(value_type, definition.AbstractWString):
        return "wstring"
    if isinstance(value_type, definition.NamespacedType):
        return "/".join(value_type.namespaced_name())
    return "unknown"


def _abbreviated_array(value, slot_type):
    element = _type_name(slot_type.value_type)
    if isinstance(slot_type, definition.Array):
        return f"<array type: {element}[{slot_type.size}]>"
    if isinstance(slot_type, definition.BoundedSequence):
        return f"<sequence type: {element}[{slot_type.maximum_size}], length: {len(value)}>"
    return f"<sequence type: {element}, length: {len(value)}>"


def _plain_value(value, slot_type, truncate_length, no_arr, no_str):
    if isinstance(value, bytes):
        text = "".join(chr(c) for c in value[:truncate_length])
        return text + "..." if truncate_length is not None and len(value) > truncate_length \
            else text
    if isinstance(value, str):
        if no_str:
            return f"<string length: <{len(value)}>>"
        if truncate_length is not None and len(value) > truncate_length:
            return value[:truncate_length] + "..."
        return value
    if isinstance(value, list | tuple | array.array | numpy.ndarray):
        if no_arr and isinstance(slot_type, definition.AbstractNestedType):
            return _abbreviated_array(value, slot_type)
        element_type = getattr(slot_type, "value_type", None)
        items = [_plain_value(v, element_type, truncate_length, no_arr, no_str)
                 for v in value[:truncate_length]]
        if truncate_length is not None and len(value) > truncate_length:
            items.append("...")
        return items
    if isinstance(value, numpy.generic):
        return value.item()
    if is_message(value):
        return message_to_dict(value, truncate_length=truncate_length, no_arr=no_arr,
                               no_str=no_str)
    return value


def message_to_dict(message, *, truncate_length=None, no_arr=False, no_str=False):
    """A message as nested dicts/lists of plain Python values, fields in .msg order.

    truncate_length cuts strings, bytes and arrays (appending '...'), no_arr replaces arrays
    by their type and length, no_str replaces strings by their length (as ros2cli does).
    """
    return {name: _plain_value(getattr(message, name), slot_type, truncate_length, no_arr,
                               no_str)
            for name, slot_type in message_fields(message)}


class _BlockDumper(yaml.SafeDumper):
    """SafeDumper that keeps the insertion order of mappings (the .msg field order)."""


_BlockDumper.add_representer(
    dict, lambda dumper, data: dumper.represent_mapping("tag:yaml.org,2002:map", data.items()))


def dump_yaml(data, flow_style=False):
    """Plain data as YAML exactly as ros2cli prints it (ends with a newline)."""
    return yaml.dump(data, Dumper=_BlockDumper, allow_unicode=True, width=sys.maxsize,
                     default_flow_style=flow_style)


def message_to_yaml(message, *, truncate_length=None, no_arr=False, no_str=False,
                    flow_style=False):
    """A message (or a plain value taken from one, e.g. by `--field`) as YAML text."""
    if is_message(message):
        data = message_to_dict(message, truncate_length=truncate_length, no_arr=no_arr,
                               no_str=no_str)
    else:
        data = _plain_value(message, None, truncate_length, no_arr, no_str)
    return dump_yaml(data, flow_style=flow_style)


def parse_yaml_mapping(text):
    """The YAML text of a message's field values as a dict ('' and '{}' give {})."""
    try:
        values = yaml.safe_load(text) if text.strip() else {}
    except yaml.YAMLError as error:
        detail = " ".join(str(error).split())
        raise MessageYamlError(f"invalid YAML: {detail}") from None
    if values is None:
        return {}
    if not isinstance(values, dict):
        raise MessageYamlError(
            f"the values must be a YAML dictionary such as \"{{data: 1}}\", got {text!r}")
    return values


def _message_class(namespaced_type):
    module = importlib.import_module(".".join(namespaced_type.namespaces))
    return getattr(module, namespaced_type.name)


def _is_time(value):
    return type(value).__module__ == "builtin_interfaces.msg._time"


def _is_header(value):
    return type(value).__module__ == "std_msgs.msg._header"


_INTEGER_RANGES = {
    **{f"int{bits}": (-(1 << (bits - 1)), (1 << (bits - 1)) - 1) for bits in (8, 16, 32, 64)},
    **{f"uint{bits}": (0, (1 << bits) - 1) for bits in (8, 16, 32, 64)},
}
_FLOATS = ("float", "double", "long double")


def _scalar(new, slot_type, path):
    """A YAML scalar converted to the Python type of a basic/string slot, range-checked."""
    name = _type_name(slot_type)
    if name in _INTEGER_RANGES:
        if isinstance(new, float) and new.is_integer():
            new = int(new)
        if not isinstance(new, int) or isinstance(new, bool):
            raise MessageYamlError(f"field '{path}' expects an integer ({name}), got {new!r}")
        low, high = _INTEGER_RANGES[name]
        if not low <= new <= high:
            raise MessageYamlError(f"field '{path}' expects a {name} in [{low}, {high}], "
                                   f"got {new}")
        return new
    if name in _FLOATS:
        if not isinstance(new, int | float) or isinstance(new, bool):
            raise MessageYamlError(f"field '{path}' expects a number ({name}), got {new!r}")
        return float(new)
    if name == "boolean":
        if not isinstance(new, bool):
            raise MessageYamlError(f"field '{path}' expects true or false, got {new!r}")
        return new
    if name in ("octet", "byte"):
        return _octet(new, path)
    if isinstance(new, dict | list | None):
        raise MessageYamlError(f"field '{path}' expects a {name}, got {new!r}")
    return str(new)


def _octet(value, path):
    if isinstance(value, bytes) and len(value) == 1:
        return value
    if isinstance(value, int) and not isinstance(value, bool) and 0 <= value <= 255:
        return bytes([value])
    raise MessageYamlError(f"field '{path}' expects a byte (0..255), got {value!r}")


def _converted(current, new, slot_type, path, stamp_setters, expand_stamps):
    """The value to assign to a field whose current value is `current`."""
    if is_message(current):
        submessage = type(current)()
        _fill(submessage, new, path, stamp_setters, expand_stamps)
        return submessage
    if not isinstance(slot_type, definition.AbstractNestedType):
        return _scalar(new, slot_type, path)
    element_type = slot_type.value_type
    items = _as_list(new, path)
    if isinstance(slot_type, definition.Array) and len(items) != slot_type.size:
        raise MessageYamlError(f"field '{path}' expects exactly {slot_type.size} values, got "
                               f"{len(items)}")
    if isinstance(slot_type, definition.BoundedSequence) and \
            len(items) > slot_type.maximum_size:
        raise MessageYamlError(f"field '{path}' takes at most {slot_type.maximum_size} "
                               f"values, got {len(items)}")
    if isinstance(element_type, definition.NamespacedType):
        element_class = _message_class(element_type)
        elements = []
        for index, item in enumerate(items):
            element = element_class()
            _fill(element, item, f"{path}[{index}]", stamp_setters, expand_stamps)
            elements.append(element)
        return elements
    elements = [_scalar(item, element_type, f"{path}[{index}]")
                for index, item in enumerate(items)]
    if isinstance(current, array.array):
        return array.array(current.typecode, elements)
    if isinstance(current, numpy.ndarray):
        return numpy.array(elements, dtype=current.dtype)
    return elements


def _as_list(value, path):
    if not isinstance(value, list | tuple):
        raise MessageYamlError(f"field '{path}' expects a list, got {value!r}")
    return value


def _fill(message, values, prefix, stamp_setters, expand_stamps):
    if not isinstance(values, dict):
        where = f"field '{prefix}' of type " if prefix else ""
        raise MessageYamlError(f"{where}{_qualified_name(message)} expects a dictionary of "
                               f"field values, got {values!r}")
    slot_types = dict(message_fields(message))
    for name, new in values.items():
        path = f"{prefix}.{name}" if prefix else str(name)
        if name not in slot_types:
            raise MessageYamlError(
                f"{_qualified_name(message)} has no field '{name}' (at '{path}'); its fields "
                f"are: {', '.join(slot_types)}")
        current = getattr(message, name)
        if expand_stamps and new == "now" and _is_time(current):
            stamp_setters.append(partial(setattr, message, name))
            continue
        if expand_stamps and new == "auto" and _is_header(current):
            stamp_setters.append(partial(setattr, current, "stamp"))
            continue
        try:
            setattr(message, name, _converted(current, new, slot_types[name], path,
                                              stamp_setters, expand_stamps))
        except MessageYamlError:
            raise
        except (AssertionError, TypeError, ValueError, OverflowError) as error:
            detail = " ".join(str(error).split()) or type(error).__name__
            raise MessageYamlError(f"field '{path}': {detail}") from None


def _qualified_name(message):
    module = type(message).__module__.split(".")
    return f"{module[0]}/{module[1]}/{type(message).__name__}"


def set_message_fields(message, values, *, expand_stamps=False):
    """Assign a dict of field values (nested dicts for nested messages, lists for arrays) to
    `message` in place, like rosidl_runtime_py.set_message_fields.

    With expand_stamps, a Header given as 'auto' or a Time given as 'now' is left to the
    caller: the returned setters take a builtin_interfaces/Time to stamp them with.
    Raises MessageYamlError naming the offending field.
    """
    stamp_setters = []
    _fill(message, values, "", stamp_setters, expand_stamps)
    return stamp_setters


def yaml_to_message(text, message_class, *, expand_stamps=False):
    """A new `message_class` instance filled from YAML text; returns (message, setters)
    where setters are those of set_message_fields."""
    message = message_class()
    setters = set_message_fields(message, parse_yaml_mapping(text), expand_stamps=expand_stamps)
    return message, setters
