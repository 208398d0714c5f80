"""`ros2 doctor`: a minimal report of the ROS setup the graph verbs see (distribution,
middleware, domain id, discovery range, number of nodes)."""

import os

import rclpy

from pushlearn_cli.graph import CliNode, add_spin_time_argument
from pushlearn_cli.graph_names import visible_node_names
from pushlearn_cli.verbs import Verb

# The pushlearn wheels are ROS 2 Jazzy; a system install sets ROS_DISTRO itself.
WHEELS_DISTRO = "jazzy"
# rmw's default when ROS_AUTOMATIC_DISCOVERY_RANGE is unset (REP 2009).
DEFAULT_DISCOVERY_RANGE = "SUBNET"


def add_arguments(parser):
    parser.add_argument("--report", "-r", action="store_true",
                        help="Print the report (always printed: accepted for compatibility)")
    add_spin_time_argument(parser)


def report_lines(node):
    """[(label, value)] of the report, with the nodes the graph shows after discovery."""
    nodes = visible_node_names(node)
    return [
        ("distribution name", os.environ.get("ROS_DISTRO") or WHEELS_DISTRO),
        ("middleware name", rclpy.get_rmw_implementation_identifier()),
        ("ROS_DOMAIN_ID", str(node.context.get_domain_id())),
        ("ROS_AUTOMATIC_DISCOVERY_RANGE",
         os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE") or DEFAULT_DISCOVERY_RANGE),
        ("ROS_STATIC_PEERS", os.environ.get("ROS_STATIC_PEERS", "")),
        ("number of nodes", str(len(nodes))),
    ]


def main(args):
    with CliNode("doctor", args.spin_time) as node:
        lines = report_lines(node)
    width = max(len(label) for label, _ in lines)
    print("\n   ROS 2 SETUP (pushlearn minimal report)")
    for label, value in lines:
        print(f"{label.ljust(width)} : {value}")
    return 0


DOCTOR = Verb("Check ROS setup and other potential issues", add_arguments, main)
