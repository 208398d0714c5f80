"""`ros2 node list` and `ros2 node info <node>`."""

import sys

from rclpy.action.graph import (
    get_action_client_names_and_types_by_node,
    get_action_server_names_and_types_by_node,
)
from rclpy.topic_or_service_is_hidden import topic_or_service_is_hidden

from pushlearn_cli.graph import CliNode, add_spin_time_argument
from pushlearn_cli.graph_names import find_node, fully_qualified_name, visible_node_names
from pushlearn_cli.verbs import Verb


def _add_list_arguments(parser):
    parser.add_argument("-a", "--all", action="store_true",
                        help="Display all nodes even hidden ones")
    parser.add_argument("-c", "--count-nodes", action="store_true",
                        help="Only display the number of nodes discovered")
    add_spin_time_argument(parser)


def _list_main(args):
    with CliNode("node_list", args.spin_time) as node:
        names = visible_node_names(node, include_hidden=args.all)
    if args.count_nodes:
        print(len(names))
        return 0
    if len(set(names)) != len(names):
        print("WARNING: Be aware that there are nodes in the graph that share an exact name, "
              "which can have unintended side effects.", file=sys.stderr)
    for name in names:
        print(name)
    return 0


def _add_info_arguments(parser):
    parser.add_argument("node_name", help="Node name to request information")
    parser.add_argument("--include-hidden", action="store_true",
                        help="Display hidden topics, services, and actions as well")
    add_spin_time_argument(parser)


def _node_query(method):
    """f(node, name, namespace) calling the rclpy Node method `method`."""
    return lambda node, name, namespace: getattr(node, method)(name, namespace)


INFO_SECTIONS = (
    ("Subscribers", _node_query("get_subscriber_names_and_types_by_node")),
    ("Publishers", _node_query("get_publisher_names_and_types_by_node")),
    ("Service Servers", _node_query("get_service_names_and_types_by_node")),
    ("Service Clients", _node_query("get_client_names_and_types_by_node")),
    ("Action Servers", get_action_server_names_and_types_by_node),
    ("Action Clients", get_action_client_names_and_types_by_node),
)


def _info_main(args):
    with CliNode("node_info", args.spin_time) as node:
        name, namespace = find_node(node, args.node_name)
        sections = [(title, sorted(list_names(node, name, namespace)))
                    for title, list_names in INFO_SECTIONS]
    print(fully_qualified_name(name, namespace))
    for title, names_and_types in sections:
        print(f"  {title}:")
        print(*[f"    {entry}: {', '.join(types)}" for entry, types in names_and_types
                if args.include_hidden or not topic_or_service_is_hidden(entry)], sep="\n")
    return 0


VERBS = {
    "info": Verb("Output information about a node", _add_info_arguments, _info_main),
    "list": Verb("Output a list of available nodes", _add_list_arguments, _list_main),
}
