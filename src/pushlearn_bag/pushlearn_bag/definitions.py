"""Message definitions and type hashes of ROS 2 interface types, read from installed packages.

A bag is self-describing: every MCAP schema holds the complete `ros2msg` definition of its
type, i.e. the `.msg` text followed by the text of every type it depends on, each preceded by a
line of 80 `=` and a line `MSG: <pkg>/<Type>` (rosbag2's LocalMessageDefinitionSource, see
rosbag2 docs/message_definition_encoding.md). Dependencies are appended depth-first, in sorted
order per level, each once.

Types derived from services and actions (`pkg/srv/X_Request`, `pkg/action/X_FeedbackMessage`,
...) have no `.msg` file of their own; their definitions are built from the `.srv`/`.action`
file following the rosidl rules for derived types, so that readers can decode them.

Type hashes (RIHS01, REP-2011) come from the `<Interface>.json` type-description files that
rosidl installs next to each interface.
"""

import json
import os
import re
import sys
from functools import cache
from pathlib import Path

SEPARATOR = "=" * 80

PRIMITIVE_TYPES = frozenset({
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
})

# A field line's type: leading word (with optional package path) followed by an optional
# array suffix and whitespace, as in rosbag2's MSG_FIELD_TYPE_REGEX.
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
_NAME = r"[a-zA-Z][a-zA-Z0-9_]*"
_TYPE_NAME = re.compile(rf"^({_NAME})/(?:({_NAME})/)?({_NAME})$")

_SERVICE_PARTS = ("Request", "Response")
_ACTION_PARTS = ("Goal", "Result", "Feedback")


class DefinitionNotFoundError(LookupError):
    """No interface file could be found for a type name."""


def split_type_name(type_name):
    """'pkg/msg/Type' or 'pkg/Type' -> (pkg, namespace, Type); ValueError when malformed."""
    match = _TYPE_NAME.match(type_name)
    if not match:
        raise ValueError(f"not a ROS 2 interface type name: {type_name!r}")
    package, namespace, name = match.groups()
    return package, namespace or "msg", name


def share_directories(package):
    """Candidate `share/<package>` directories: every prefix on AMENT_PREFIX_PATH, then the
    running interpreter's prefix (where pip-installed ROS 2 packages put their share files)."""
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    prefixes.append(sys.prefix)
    return [Path(prefix) / "share" / package for prefix in prefixes]


def _find_interface_file(package, namespace, filename):
    for share in share_directories(package):
        candidate = share / namespace / filename
        if candidate.is_file():
            return candidate
    raise DefinitionNotFoundError(f"{package}/{namespace}/{filename} not found under any "
                                  "share directory on AMENT_PREFIX_PATH")


def _split_sections(text):
    """Sections of a .srv/.action file, separated by lines consisting of `---`."""
    sections = [[]]
    for line in text.splitlines(keepends=True):
        if line.strip() == "---":
            sections.append([])
        else:
            sections[-1].append(line)
    return ["".join(lines) for lines in sections]


def _derived_text(package, namespace, name):
    """Definition text of a type derived from a .srv or .action file (rosidl derived types)."""
    if namespace == "srv":
        base, _, part = name.rpartition("_")
        if part == "Event" and base:
            return (f"service_msgs/ServiceEventInfo info\n"
                    f"{package}/srv/{base}_Request[<=1] request\n"
                    f"{package}/srv/{base}_Response[<=1] response\n")
        if part in _SERVICE_PARTS and base:
            text = _find_interface_file(package, "srv", f"{base}.srv").read_text()
            return _split_sections(text)[_SERVICE_PARTS.index(part)]
    if namespace == "action":
        for suffix, template in _ACTION_WRAPPERS.items():
            if name.endswith(suffix) and len(name) > len(suffix):
                return template.format(pkg=package, base=name[: -len(suffix)])
        base, _, part = name.rpartition("_")
        if part in _ACTION_PARTS and base:
            text = _find_interface_file(package, "action", f"{base}.action").read_text()
            return _split_sections(text)[_ACTION_PARTS.index(part)]
    raise DefinitionNotFoundError(f"{package}/{namespace}/{name}: no interface file")


# Wrapper messages rosidl generates for each action (design.ros2.org "Actions"). Field types
# keep their namespace (`pkg/action/X_Feedback`) so that the RIHS01 hash readers compute from
# the text equals the installed one (rosbags checks it).
_ACTION_WRAPPERS = {
    "_FeedbackMessage": ("unique_identifier_msgs/UUID goal_id\n"
                         "{pkg}/action/{base}_Feedback feedback\n"),
    "_SendGoal_Request": ("unique_identifier_msgs/UUID goal_id\n"
                          "{pkg}/action/{base}_Goal goal\n"),
    "_SendGoal_Response": "bool accepted\nbuiltin_interfaces/Time stamp\n",
    "_GetResult_Request": "unique_identifier_msgs/UUID goal_id\n",
    "_GetResult_Response": "int8 status\n{pkg}/action/{base}_Result result\n",
}


@cache
def definition_text(type_name):
    """The interface text of one type (no dependencies), e.g. the content of its .msg file."""
    package, namespace, name = split_type_name(type_name)
    try:
        return _find_interface_file(package, namespace, f"{name}.msg").read_text()
    except DefinitionNotFoundError:
        return _derived_text(package, namespace, name)


def dependencies(text, package):
    """Non-primitive field types referenced by a definition text, as rosbag2 parses them:
    names without a package are taken from `package`."""
    found = set()
    for match in _FIELD_TYPE.finditer(text):
        field_type = match.group(1)
        if field_type in PRIMITIVE_TYPES:
            continue
        found.add(field_type if "/" in field_type else f"{package}/{field_type}")
    return sorted(found)


@cache
def full_definition(type_name):
    """Complete `ros2msg` definition of `type_name`: its text, then every dependency after the
    80-`=` separator and `MSG: pkg/Type` line (rosbag2 LocalMessageDefinitionSource)."""
    seen = set()

    def append(name, depth):
        if depth <= 0:
            raise DefinitionNotFoundError(f"dependency recursion too deep in {type_name}")
        text = definition_text(name)
        for dep in dependencies(text, split_type_name(name)[0]):
            if dep not in seen:
                seen.add(dep)
                text += f"\n{SEPARATOR}\nMSG: {dep}\n" + append(dep, depth - 1)
        return text

    return append(type_name, 50)


@cache
def type_hash(type_name):
    """RIHS01 type hash of `type_name` from its installed type-description JSON, or '' when
    no description is installed."""
    package, namespace, name = split_type_name(type_name)
    interface = name
    if namespace in ("srv", "action"):
        interface = _interface_of_derived(package, namespace, name)
    try:
        path = _find_interface_file(package, namespace, f"{interface}.json")
    except DefinitionNotFoundError:
        return ""
    wanted = f"{package}/{namespace}/{name}"
    for entry in json.loads(path.read_text()).get("type_hashes", []):
        if entry.get("type_name") == wanted:
            return entry.get("hash_string", "")
    return ""


def _interface_of_derived(package, namespace, name):
    """The .srv/.action file a derived type comes from: the longest prefix of `name` (cut at
    underscores) for which such a file exists."""
    parts = name.split("_")
    for end in range(len(parts), 0, -1):
        candidate = "_".join(parts[:end])
        try:
            _find_interface_file(package, namespace, f"{candidate}.{namespace}")
        except DefinitionNotFoundError:
            continue
        return candidate
    return name
