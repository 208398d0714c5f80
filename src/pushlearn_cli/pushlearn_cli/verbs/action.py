"""`ros2 action list [-t] [-c]`, `ros2 action info <action> [-t] [-c]` and
`ros2 action send_goal <action> <type> <yaml> [--feedback]`."""

import time

import rclpy
from action_msgs.msg import GoalStatus
from rclpy.action import ActionClient
from rclpy.action.graph import (
    get_action_client_names_and_types_by_node,
    get_action_names_and_types,
    get_action_server_names_and_types_by_node,
)

from pushlearn_cli.errors import CliError
from pushlearn_cli.graph import CliNode, add_spin_time_argument, expand_name, spin_until_done
from pushlearn_cli.graph_names import fully_qualified_name, print_names
from pushlearn_cli.interface_types import import_interface
from pushlearn_cli.message_yaml import message_to_yaml, yaml_to_message
from pushlearn_cli.verbs import Verb
from pushlearn_cli.verbs.named_entities import format_name_line

GOAL_STATUS_NAMES = {
    GoalStatus.STATUS_ACCEPTED: "ACCEPTED",
    GoalStatus.STATUS_EXECUTING: "EXECUTING",
    GoalStatus.STATUS_CANCELING: "CANCELING",
    GoalStatus.STATUS_SUCCEEDED: "SUCCEEDED",
    GoalStatus.STATUS_CANCELED: "CANCELED",
    GoalStatus.STATUS_ABORTED: "ABORTED",
}


def goal_status_name(status):
    """ros2cli's name of an action_msgs/GoalStatus status code."""
    return GOAL_STATUS_NAMES.get(status, "UNKNOWN")


def _add_send_goal_arguments(parser):
    parser.add_argument("action_name", help="Name of the ROS action (e.g. '/fibonacci')")
    parser.add_argument("action_type",
                        help="Type of the ROS action "
                             "(e.g. 'example_interfaces/action/Fibonacci')")
    parser.add_argument("goal", help="Goal request values in YAML format (e.g. '{order: 10}')")
    parser.add_argument("-f", "--feedback", action="store_true",
                        help="Echo feedback messages for the goal")
    parser.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                        help="Give up (exit status 1, cancelling the goal) when there is no "
                             "result within this time; default: wait forever")


def _print_feedback(feedback):
    print(f"Feedback:\n    {message_to_yaml(feedback.feedback)}", flush=True)


def _cancel(node, goal_handle):
    print("Canceling goal...", flush=True)
    response = spin_until_done(node, goal_handle.cancel_goal_async(), None, "canceling goal")
    if len(response.goals_canceling) != 1:
        raise CliError("Failed to cancel goal")
    print("Goal canceled.", flush=True)


def _send_goal_main(args):
    action_class = import_interface(args.action_type, "action")
    goal, _ = yaml_to_message(args.goal, action_class.Goal)
    deadline = None if args.timeout is None else time.monotonic() + args.timeout
    package, name = args.action_type.split("/")[0], args.action_type.split("/")[-1]
    with CliNode(f"send_goal_{package}_{name}", keep_running_on_sigint=True) as node:
        client = ActionClient(node, action_class, args.action_name)
        print("Waiting for an action server to become available...", flush=True)
        while not client.wait_for_server(timeout_sec=0.1):
            if deadline is not None and time.monotonic() > deadline:
                raise CliError(f"action server '{args.action_name}' not available within "
                               f"{args.timeout:g} s")
        print(f"Sending goal:\n     {message_to_yaml(goal)}", flush=True)
        goal_handle = spin_until_done(
            node, client.send_goal_async(goal, _print_feedback if args.feedback else None),
            deadline, "sending goal")
        if not goal_handle.accepted:
            print("Goal was rejected.", flush=True)
            return 0
        print(f"Goal accepted with ID: {bytes(goal_handle.goal_id.uuid).hex()}\n", flush=True)
        try:
            result = spin_until_done(node, goal_handle.get_result_async(), deadline,
                                      "getting result")
        except BaseException:
            finished = (GoalStatus.STATUS_SUCCEEDED, GoalStatus.STATUS_CANCELED,
                        GoalStatus.STATUS_ABORTED)
            if goal_handle.status not in finished and rclpy.ok():
                _cancel(node, goal_handle)
            raise
        print(f"Result:\n    {message_to_yaml(result.result)}", flush=True)
        print(f"Goal finished with status: {goal_status_name(result.status)}", flush=True)
    return 0


def _add_list_arguments(parser):
    parser.add_argument("-t", "--show-types", action="store_true",
                        help="Additionally show the action type")
    parser.add_argument("-c", "--count-actions", action="store_true",
                        help="Only display the number of actions discovered")
    add_spin_time_argument(parser)


def _list_main(args):
    with CliNode("action_list", args.spin_time) as node:
        actions = sorted(get_action_names_and_types(node))
    print_names([format_name_line(name, types, args.show_types) for name, types in actions],
                args.count_actions)
    return 0


def _add_info_arguments(parser):
    parser.add_argument("action_name", help="Name of the ROS action to get info "
                                            "(e.g. '/fibonacci')")
    parser.add_argument("-t", "--show-types", action="store_true",
                        help="Additionally show the action type")
    parser.add_argument("-c", "--count", action="store_true",
                        help="Only display the number of action clients and action servers")
    add_spin_time_argument(parser)


def _endpoints(node, action, by_node):
    """[(fully qualified node name, types)] of the nodes whose by_node(...) lists `action`."""
    found = []
    for name, namespace in sorted(node.get_node_names_and_namespaces()):
        types = dict(by_node(node, name, namespace)).get(action)
        if types:
            found.append((fully_qualified_name(name, namespace), types))
    return found


def _info_main(args):
    with CliNode("action_info", args.spin_time) as node:
        action = expand_name(node, args.action_name)
        clients = _endpoints(node, action, get_action_client_names_and_types_by_node)
        servers = _endpoints(node, action, get_action_server_names_and_types_by_node)
    print(f"Action: {action}")
    for title, endpoints in (("Action clients", clients), ("Action servers", servers)):
        print(f"{title}: {len(endpoints)}")
        if not args.count:
            for name, types in endpoints:
                print(f"    {format_name_line(name, types, args.show_types)}")
    return 0


VERBS = {
    "info": Verb("Print information about an action", _add_info_arguments, _info_main),
    "list": Verb("Output a list of action names", _add_list_arguments, _list_main),
    "send_goal": Verb("Send an action goal", _add_send_goal_arguments, _send_goal_main),
}
