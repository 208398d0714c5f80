"""`ros2 param list [<node>]`, `ros2 param get <node> <name>`, `ros2 param set <node> <name>
<value>` and `ros2 param dump <node>` through the parameter services every rclpy node offers
(rcl_interfaces ListParameters, GetParameters, SetParameters), with ros2cli Jazzy's output
(ros2param/verb/set.py, dump.py)."""

import sys
import time

import yaml
from rcl_interfaces.msg import Parameter, ParameterType
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
from rclpy.parameter import PARAMETER_SEPARATOR_STRING, get_parameter_value

from pushlearn_cli.errors import CliError
from pushlearn_cli.graph import CliNode, add_spin_time_argument, spin_for, spin_until_done
from pushlearn_cli.graph_names import find_node, fully_qualified_name, visible_node_names
from pushlearn_cli.verbs import Verb

SERVICE_TIMEOUT = 5.0
# ParameterValue type -> (field, ros2cli's label); arrays are labelled "values are".
VALUE_FIELDS = {
    ParameterType.PARAMETER_BOOL: ("bool_value", "Boolean value is"),
    ParameterType.PARAMETER_INTEGER: ("integer_value", "Integer value is"),
    ParameterType.PARAMETER_DOUBLE: ("double_value", "Double value is"),
    ParameterType.PARAMETER_STRING: ("string_value", "String value is"),
    ParameterType.PARAMETER_BYTE_ARRAY: ("byte_array_value", "Byte values are"),
    ParameterType.PARAMETER_BOOL_ARRAY: ("bool_array_value", "Boolean values are"),
    ParameterType.PARAMETER_INTEGER_ARRAY: ("integer_array_value", "Integer values are"),
    ParameterType.PARAMETER_DOUBLE_ARRAY: ("double_array_value", "Double values are"),
    ParameterType.PARAMETER_STRING_ARRAY: ("string_array_value", "String values are"),
}


def call_parameter_service(node, full_node_name, service_type, suffix, request):
    """The response of `full_node_name`'s parameter service `suffix` (e.g. 'list_parameters');
    CliError when it does not answer within SERVICE_TIMEOUT."""
    client = node.create_client(service_type, f"{full_node_name.rstrip('/')}/{suffix}")
    try:
        if not client.wait_for_service(timeout_sec=SERVICE_TIMEOUT):
            raise CliError(f"Node '{full_node_name}' offers no {suffix} service")
        return spin_until_done(node, client.call_async(request),
                               time.monotonic() + SERVICE_TIMEOUT, f"calling {suffix}")
    finally:
        node.destroy_client(client)


def format_value(value):
    """ros2cli's line for a ParameterValue, e.g. 'Double value is: 2.5'; None when unset."""
    if value.type not in VALUE_FIELDS:
        return None
    field, label = VALUE_FIELDS[value.type]
    return f"{label}: {getattr(value, field)}"


def _add_list_arguments(parser):
    parser.add_argument("node_name", nargs="?", help="Name of the ROS node")
    parser.add_argument("--include-hidden-nodes", action="store_true",
                        help="Consider hidden nodes as well")
    parser.add_argument("--param-prefixes", nargs="+", default=[],
                        help="Only list parameters with the provided prefixes")
    add_spin_time_argument(parser)


def _list_main(args):
    with CliNode("param_list", args.spin_time) as node:
        if args.node_name:
            nodes = [fully_qualified_name(*find_node(node, args.node_name))]
        else:
            nodes = visible_node_names(node, include_hidden=args.include_hidden_nodes)
        request = ListParameters.Request(prefixes=args.param_prefixes)
        listed = [(name, call_parameter_service(node, name, ListParameters, "list_parameters",
                                                request).result.names) for name in nodes]
    for name, parameters in listed:
        if not args.node_name:
            print(f"{name}:")
        for parameter in sorted(parameters):
            print(f"  {parameter}")
    return 0


def _add_get_arguments(parser):
    parser.add_argument("node_name", help="Name of the ROS node")
    parser.add_argument("parameter_name", help="Name of the parameter")
    parser.add_argument("--hide-type", action="store_true",
                        help="Hide the type information")
    add_spin_time_argument(parser)


def _get_main(args):
    with CliNode("param_get", args.spin_time) as node:
        full_name = fully_qualified_name(*find_node(node, args.node_name))
        response = call_parameter_service(node, full_name, GetParameters, "get_parameters",
                                          GetParameters.Request(names=[args.parameter_name]))
    line = format_value(response.values[0]) if response.values else None
    if line is None:
        raise CliError("Parameter not set.")
    print(line.split(": ", 1)[1] if args.hide_type else line)
    return 0


def _add_node_arguments(parser):
    """ros2cli's node_name, --include-hidden-nodes and --timeout of `param set|dump`."""
    parser.add_argument("node_name", help="Name of the ROS node")
    parser.add_argument("--include-hidden-nodes", action="store_true",
                        help="Consider hidden nodes as well")
    add_spin_time_argument(parser)


def _add_timeout_argument(parser):
    parser.add_argument("--timeout", metavar="N", type=int, default=1,
                        help="Wait for N seconds until node becomes available "
                             "(default %(default)s sec)")


def wait_for_node(node, node_name, include_hidden, timeout):
    """The fully qualified name of `node_name` once it is in the graph (waiting up to
    `timeout` s beyond discovery); CliError 'Node not found' (ros2cli's message) otherwise."""
    full_name = node_name if node_name.startswith("/") else f"/{node_name}"
    deadline = time.monotonic() + timeout
    while full_name not in visible_node_names(node, include_hidden=include_hidden):
        if time.monotonic() >= deadline:
            raise CliError("Node not found")
        spin_for(node, 0.1)
    return full_name


def _add_set_arguments(parser):
    _add_node_arguments(parser)
    parser.add_argument("parameter_name", help="Name of the parameter")
    parser.add_argument("value", help="Value of the parameter")
    _add_timeout_argument(parser)


def _set_main(args):
    """The value is read as YAML (rclpy's get_parameter_value: '2' an integer, '2.0' a double,
    '[1, 2]' an integer array, 'true' a boolean, anything else a string). As in ros2cli, a
    refused value prints 'Setting parameter failed: <reason>' on stderr and exits 0."""
    with CliNode("param_set", args.spin_time) as node:
        full_name = wait_for_node(node, args.node_name, args.include_hidden_nodes, args.timeout)
        parameter = Parameter(name=args.parameter_name,
                              value=get_parameter_value(string_value=args.value))
        response = call_parameter_service(node, full_name, SetParameters, "set_parameters",
                                          SetParameters.Request(parameters=[parameter]))
    result = response.results[0]
    reason = f": {result.reason}" if result.reason else ""
    if result.successful:
        print(f"Set parameter successful{reason}")
    else:
        print(f"Setting parameter failed{reason}", file=sys.stderr)
    return 0


def python_value(value):
    """A ParameterValue as the Python value `ros2 param dump` writes (arrays as lists)."""
    if value.type not in VALUE_FIELDS:
        return None
    field_value = getattr(value, VALUE_FIELDS[value.type][0])
    return list(field_value) if value.type >= ParameterType.PARAMETER_BYTE_ARRAY else field_value


def nest_parameters(names, values):
    """{'a': {'b': v}} from names like 'a.b' (ros2cli's DumpVerb.insert_dict)."""
    nested = {}
    for name, value in zip(names, values, strict=True):
        *groups, leaf = name.split(PARAMETER_SEPARATOR_STRING)
        branch = nested
        for group in groups:
            branch = branch.setdefault(group, {})
        branch[leaf] = value
    return nested


def dump_yaml(full_name, names, values):
    """The YAML document `ros2 param dump` prints: {node: {ros__parameters: {...}}}."""
    parameters = nest_parameters(names, [python_value(value) for value in values])
    return yaml.dump({full_name: {"ros__parameters": parameters}}, default_flow_style=False)


def _add_dump_arguments(parser):
    _add_node_arguments(parser)
    _add_timeout_argument(parser)


def _dump_main(args):
    with CliNode("param_dump", args.spin_time) as node:
        full_name = wait_for_node(node, args.node_name, args.include_hidden_nodes, args.timeout)
        names = sorted(call_parameter_service(node, full_name, ListParameters, "list_parameters",
                                              ListParameters.Request()).result.names)
        values = call_parameter_service(node, full_name, GetParameters, "get_parameters",
                                        GetParameters.Request(names=names)).values
    print(dump_yaml(full_name, names, values))
    return 0


VERBS = {
    "dump": Verb("Show all of the parameters of a node in a YAML file format",
                 _add_dump_arguments, _dump_main),
    "get": Verb("Get parameter", _add_get_arguments, _get_main),
    "list": Verb("Output a list of available parameters", _add_list_arguments, _list_main),
    "set": Verb("Set parameter", _add_set_arguments, _set_main),
}
