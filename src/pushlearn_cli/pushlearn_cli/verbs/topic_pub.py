"""`ros2 topic pub [--once] [-r RATE] [-t TIMES] <topic> <type> [<yaml>]`."""

import time

import rclpy

from pushlearn_cli.errors import CliError
from pushlearn_cli.graph import CliNode, expand_name, spin_for
from pushlearn_cli.interface_types import import_interface
from pushlearn_cli.message_yaml import yaml_to_message
from pushlearn_cli.qos import add_qos_arguments, profile_from_arguments
from pushlearn_cli.verbs import Verb


def _positive_float(text):
    value = float(text)
    if not value > 0:
        raise ValueError(text)
    return value


def _add_arguments(parser):
    parser.add_argument("topic_name", help="Name of the ROS topic to publish to (e.g. '/chatter')")
    parser.add_argument("message_type", help="Type of the ROS message (e.g. 'std_msgs/String')")
    parser.add_argument("values", nargs="?", default="{}",
                        help="Values to fill the message with in YAML format (e.g. 'data: "
                             "Hello World'), otherwise the message will be published with "
                             "default values")
    parser.add_argument("-r", "--rate", metavar="N", type=_positive_float, default=1.0,
                        help="Publishing rate in Hz (default: 1)")
    parser.add_argument("-p", "--print", metavar="N", type=int, default=1,
                        help="Only print every N-th published message (default: 1)")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("-1", "--once", action="store_true", help="Publish one message and exit")
    group.add_argument("-t", "--times", type=int, metavar="TIMES", default=0,
                       help="Publish this number of times and then exit")
    parser.add_argument("-w", "--wait-matching-subscriptions", type=int, default=None,
                        help="Wait until finding the specified number of matching "
                             "subscriptions. Defaults to 1 when using --once/--times, "
                             "otherwise defaults to 0.")
    parser.add_argument("--max-wait-time-secs", type=float, default=None,
                        help="How long to wait for matching subscriptions (default: forever)")
    parser.add_argument("--keep-alive", metavar="N", type=float, default=0.1,
                        help="Keep publishing node alive for N seconds after the last msg "
                             "(default: 0.1)")
    parser.add_argument("-n", "--node-name", help="Name of the created publishing node")
    add_qos_arguments(parser, "publish", "default")


def _wait_for_subscriptions(node, publisher, count, max_wait):
    print(f"Waiting for at least {count} matching subscription(s)...", flush=True)
    deadline = None if max_wait is None else time.monotonic() + max_wait
    while publisher.get_subscription_count() < count:
        if deadline is not None and time.monotonic() > deadline:
            raise CliError(f"Timed out waiting for {count} matching subscription(s)")
        rclpy.spin_once(node, timeout_sec=0.1)


def _main(args):
    times = 1 if args.once else args.times
    wanted = args.wait_matching_subscriptions
    if wanted is None:
        wanted = 1 if times else 0
    message_class = import_interface(args.message_type, "msg")
    message, stamp_setters = yaml_to_message(args.values, message_class, expand_stamps=True)
    with CliNode("publisher", name=args.node_name) as node:
        topic = expand_name(node, args.topic_name)
        publisher = node.create_publisher(message_class, topic, profile_from_arguments(args))
        if wanted > 0:
            _wait_for_subscriptions(node, publisher, wanted, args.max_wait_time_secs)
        print("publisher: beginning loop", flush=True)
        count = 0

        def publish_once():
            nonlocal count
            now = node.get_clock().now().to_msg()
            for set_stamp in stamp_setters:
                set_stamp(now)
            count += 1
            if args.print and count % args.print == 0:
                print(f"publishing #{count}: {message!r}\n", flush=True)
            publisher.publish(message)

        publish_once()
        if times != 1:
            timer = node.create_timer(1.0 / args.rate, publish_once)
            while times == 0 or count < times:
                rclpy.spin_once(node)
            node.destroy_timer(timer)
        spin_for(node, args.keep_alive)  # lets the last message reach the wire
    return 0


PUB = Verb("Publish a message to a topic", _add_arguments, _main)
