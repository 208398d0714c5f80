"""`ros2 topic echo <topic> [type]`: messages as YAML documents separated by '---', with
the QoS matched to the topic's publishers."""

import sys
import time

import rclpy

from pushlearn_cli.errors import CliError
from pushlearn_cli.graph import (
    NAMED_ENTITY_WAIT,
    CliNode,
    discovered_topic_type,
    expand_name,
    spin_for,
    wait_for_types,
)
from pushlearn_cli.interface_types import import_interface
from pushlearn_cli.message_yaml import is_message, message_to_yaml
from pushlearn_cli.qos import add_qos_arguments, matching_subscription_profile
from pushlearn_cli.verbs import Verb, int_at_least

DEFAULT_TRUNCATE_LENGTH = 128
DISCOVERY_SPIN_TIME = 0.1


def _add_arguments(parser):
    parser.add_argument("topic_name", help="Name of the ROS topic to listen to (e.g. '/chatter')")
    parser.add_argument("message_type", nargs="?",
                        help="Type of the ROS message (e.g. 'std_msgs/msg/String')")
    add_qos_arguments(parser, "subscribe", "sensor_data")
    parser.add_argument("--field", type=str, default=None,
                        help="Echo a selected field of a message. Use '.' to select sub-fields "
                             "(e.g. 'header.stamp')")
    parser.add_argument("--full-length", "-f", action="store_true",
                        help="Output all elements for arrays, bytes, and strings (otherwise "
                             "truncated after --truncate-length elements with '...')")
    parser.add_argument("--truncate-length", "-l", type=int_at_least(0, "nonnegative_int"),
                        default=DEFAULT_TRUNCATE_LENGTH,
                        help="The length to truncate arrays, bytes, and strings to "
                             f"(default: {DEFAULT_TRUNCATE_LENGTH})")
    parser.add_argument("--no-arr", action="store_true", help="Don't print array fields")
    parser.add_argument("--no-str", action="store_true", help="Don't print string fields")
    parser.add_argument("--flow-style", action="store_true",
                        help="Print collections in flow style rather than block style")
    parser.add_argument("--once", action="store_true", help="Print the first message and exit")
    parser.add_argument("--timeout", type=float, default=None, metavar="SECONDS",
                        help="Give up (exit status 1) when no message arrived within this time; "
                             "default: wait forever")


def select_field(message, field_path):
    """The value at 'a.b.c' inside a message; None path selects the message itself."""
    value = message
    for name in field_path.split(".") if field_path else ():
        if not is_message(value) or name not in value.get_fields_and_field_types():
            raise CliError(f"Invalid field '{field_path}': {type(value).__name__} has no field "
                           f"'{name}'")
        value = getattr(value, name)
    return value


def format_value(value, args):
    """One echoed document: YAML for messages and containers, the plain text for scalars."""
    truncate_length = None if args.full_length else args.truncate_length
    if is_message(value) or isinstance(value, list | tuple) or hasattr(value, "tolist"):
        return message_to_yaml(value, truncate_length=truncate_length, no_arr=args.no_arr,
                               no_str=args.no_str, flow_style=args.flow_style)
    return f"{value}\n"


def _main(args):
    deadline = None if args.timeout is None else time.monotonic() + args.timeout
    message_class = None
    if args.message_type is not None:
        message_class = import_interface(args.message_type, "msg")
        select_field(message_class(), args.field)
    with CliNode("echo") as node:
        topic = expand_name(node, args.topic_name)
        wait = float("inf") if deadline is None else max(0.0, deadline - time.monotonic())
        if message_class is None:
            message_class = import_interface(discovered_topic_type(node, topic, wait), "msg")
            select_field(message_class(), args.field)
        else:  # the publishers' QoS, if they are there, decide the subscription's
            wait_for_types(node, node.get_topic_names_and_types, topic,
                           min(wait, NAMED_ENTITY_WAIT))
        spin_for(node, DISCOVERY_SPIN_TIME)  # publisher QoS arrive with the endpoints
        profile, warnings = matching_subscription_profile(
            args, [info.qos_profile for info in node.get_publishers_info_by_topic(topic)])
        for warning in warnings:
            print(warning, file=sys.stderr)
        received = 0

        def on_message(message):
            nonlocal received
            if args.once and received:
                return
            received += 1
            print(format_value(select_field(message, args.field), args), end="---\n",
                  flush=True)

        node.create_subscription(message_class, topic, on_message, profile)
        while not (args.once and received):
            if deadline is not None and time.monotonic() > deadline:
                raise CliError(f"no message on '{topic}' within {args.timeout:g} s")
            rclpy.spin_once(node, timeout_sec=0.1)
    return 0


ECHO = Verb("Output messages from a topic", _add_arguments, _main)
