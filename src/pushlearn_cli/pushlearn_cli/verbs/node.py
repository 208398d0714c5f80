"""`ros2 node list`."""

import sys

from pushlearn_cli.graph import HIDDEN_NODE_PREFIX, CliNode, add_spin_time_argument
from pushlearn_cli.verbs import Verb


def fully_qualified_name(name, namespace):
    """'/ns/name' from a node's name and namespace ('/' for the root namespace)."""
    return f"{namespace.rstrip('/')}/{name}"


def _add_list_arguments(parser):
    parser.add_argument("-a", "--all", action="store_true",
                        help="Display all nodes even hidden ones")
    parser.add_argument("-c", "--count-nodes", action="store_true",
                        help="Only display the number of nodes discovered")
    add_spin_time_argument(parser)


def _list_main(args):
    with CliNode("node_list", args.spin_time) as node:
        own = node.get_name()
        found = node.get_node_names_and_namespaces()
    names = sorted(fully_qualified_name(name, namespace) for name, namespace in found
                   if name != own and (args.all or not name.startswith(HIDDEN_NODE_PREFIX)))
    if args.count_nodes:
        print(len(names))
        return 0
    if len(set(names)) != len(names):
        print("WARNING: Be aware that there are nodes in the graph that share an exact name, "
              "which can have unintended side effects.", file=sys.stderr)
    for name in names:
        print(name)
    return 0


VERBS = {"list": Verb("Output a list of available nodes", _add_list_arguments, _list_main)}
