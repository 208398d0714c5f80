"""`ros2 param list [<node>]` and `ros2 param get <node> <name>` through the parameter
services every rclpy node offers (rcl_interfaces ListParameters, GetParameters)."""

import time

from rcl_interfaces.msg import ParameterType
from rcl_interfaces.srv import GetParameters, ListParameters

from pushlearn_cli.errors import CliError
from pushlearn_cli.graph import CliNode, add_spin_time_argument, spin_until_done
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


VERBS = {
    "get": Verb("Get parameter", _add_get_arguments, _get_main),
    "list": Verb("Output a list of available parameters", _add_list_arguments, _list_main),
}
