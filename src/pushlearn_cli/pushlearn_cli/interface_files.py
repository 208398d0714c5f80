"""Interface definitions as installed: the ament index resource `rosidl_interfaces` names
each package's interfaces, their text lies in <prefix>/share/<pkg>/msg|srv|action/."""

import os

from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
from ament_index_python.resources import get_resource, get_resources

from pushlearn_cli.errors import CliError

KINDS = ("msg", "srv", "action")
PRIMITIVE_TYPES = {
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring"}


def interfaces_by_package():
    """{package: sorted ['msg/Name', 'srv/Name', ...]} of every package with interfaces."""
    found = {}
    for package in sorted(get_resources("rosidl_interfaces")):
        content, _ = get_resource("rosidl_interfaces", package)
        names = {os.path.splitext(line.strip())[0] for line in content.splitlines()
                 if line.strip().split("/")[0] in KINDS}
        found[package] = sorted(names)
    return found


def split_type_name(type_name):
    """('pkg', 'kind', 'Name') of 'pkg/kind/Name' (or 'pkg/Name', kind guessed from the
    files installed); CliError for anything else."""
    parts = type_name.split("/")
    if len(parts) == 2:
        for kind in KINDS:
            if os.path.isfile(_definition_path(parts[0], kind, parts[1], missing_ok=True)):
                return parts[0], kind, parts[1]
        raise CliError(f"Unknown interface '{type_name}'")
    if len(parts) != 3 or parts[1] not in KINDS or not all(parts):
        raise CliError(f"Invalid interface type '{type_name}' (expected 'pkg/msg|srv|action/"
                       "Name')")
    return tuple(parts)


def _definition_path(package, kind, name, missing_ok=False):
    try:
        share = get_package_share_directory(package)
    except (PackageNotFoundError, ValueError):
        if missing_ok:
            return ""
        raise CliError(f"Unknown package '{package}'") from None
    return os.path.join(share, kind, f"{name}.{kind}")


def definition_text(package, kind, name):
    """The installed text of <share>/<pkg>/<kind>/<name>.<kind>; CliError when missing."""
    path = _definition_path(package, kind, name)
    if not os.path.isfile(path):
        raise CliError(f"Unknown interface '{package}/{kind}/{name}'")
    with open(path, encoding="utf-8") as handle:
        return handle.read()


def nested_message_type(line, package):
    """(pkg, name) of the message type a definition line's field has, None for a primitive
    type, a constant of one, a separator or a comment."""
    tokens = line.split("#", 1)[0].split()
    if len(tokens) < 2:
        return None
    base = tokens[0].split("[", 1)[0].split("<=", 1)[0]
    if base in PRIMITIVE_TYPES:
        return None
    if "/" in base:
        parts = base.split("/")
        return parts[0], parts[-1]
    return ("std_msgs", base) if base == "Header" else (package, base)


def expanded_lines(text, package, indent="", keep_comments=True):
    """The definition's lines, each field of a message type followed by that message's
    definition (comments and blank lines left out), indented by one tab per level, as
    `ros2 interface show` prints them."""
    lines = []
    for line in text.splitlines():
        shown = line if keep_comments else line.split("#", 1)[0].rstrip()
        if keep_comments or shown.strip():
            lines.append(indent + shown)
        nested = nested_message_type(line, package)
        if nested is not None:
            lines += expanded_lines(definition_text(nested[0], "msg", nested[1]), nested[0],
                                    indent + "\t", keep_comments=False)
    return lines
