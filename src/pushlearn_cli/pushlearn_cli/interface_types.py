"""Interface type names ('pkg/msg/Type' or 'pkg/Type') -> generated Python classes."""

import importlib

from pushlearn_cli.errors import CliError

_MEMBERS = {
    "msg": ("get_fields_and_field_types",),
    "srv": ("Request", "Response"),
    "action": ("Goal", "Result", "Feedback"),
}


def import_interface(type_name, kind):
    """The class of the interface `type_name` of kind 'msg', 'srv' or 'action'.

    Accepts 'pkg/kind/Type' and the short form 'pkg/Type'; anything else, an unknown
    package or type, or a type of another kind raises CliError (exit status 1, as ros2cli).
    """
    parts = type_name.split("/")
    if len(parts) == 2:
        parts = [parts[0], kind, parts[1]]
    if len(parts) != 3 or not all(parts) or parts[1] != kind:
        raise CliError(f"invalid {kind} type '{type_name}' (expected 'pkg/{kind}/Type' or "
                       "'pkg/Type')")
    package, _, name = parts
    try:
        module = importlib.import_module(f"{package}.{kind}")
    except ImportError:
        raise CliError(f"unknown {kind} type '{type_name}': no interface package '{package}'") \
            from None
    interface = getattr(module, name, None)
    if interface is None or not all(hasattr(interface, m) for m in _MEMBERS[kind]):
        raise CliError(f"unknown {kind} type '{type_name}': package '{package}' has no "
                       f"{kind} '{name}'")
    return interface
