"""What `ros2 topic hz|bw|delay` share: their --window and DirectNode options, and the loop
that subscribes to a topic once its type is known and reports once a second."""

import rclpy
from rclpy.qos import qos_profile_sensor_data

from pushlearn_cli.graph import CliNode, discovered_topic_type, expand_name
from pushlearn_cli.interface_types import import_interface
from pushlearn_cli.verbs import int_at_least

REPORT_PERIOD = 1.0


def add_window_argument(parser, default, help_text, metavar=None):
    """ros2cli's --window/-w (a positive_int) with `help_text` and the default appended."""
    parser.add_argument("--window", "-w", type=int_at_least(1, "positive_int"), default=default,
                        metavar=metavar, help=f"{help_text} (default: {default})")


def add_direct_node_arguments(parser):
    """ros2cli's DirectNode options: --spin-time (accepted; the topic is waited for instead)
    and -s/--use-sim-time (the CLI node's clock follows /clock)."""
    parser.add_argument("--spin-time", type=float, default=0.5,
                        help="Spin time in seconds to wait for discovery (accepted for "
                             "compatibility: the topic's discovery is waited for)")
    parser.add_argument("-s", "--use-sim-time", action="store_true",
                        help="Enable ROS simulation time")


def watch_topic(role, args, on_message, report, raw=False, check_type=None, subscribed=None):
    """Until Ctrl-C: wait for `args.topic`'s type (check_type(message class) may refuse it),
    subscribe (sensor-data QoS; serialized bytes when `raw`), call subscribed(topic), then
    on_message(now_ns, message) for each message and report(now_ns) every second, now_ns on
    the node's clock (simulated time with `args.use_sim_time`)."""
    with CliNode(role, use_sim_time=args.use_sim_time) as node:
        topic = expand_name(node, args.topic)
        message_class = import_interface(discovered_topic_type(node, topic, float("inf")), "msg")
        if check_type is not None:
            check_type(message_class)
        clock = node.get_clock()
        node.create_subscription(
            message_class, topic,
            lambda message: on_message(clock.now().nanoseconds, message),
            qos_profile_sensor_data, raw=raw)
        if subscribed is not None:
            subscribed(topic)
        node.create_timer(REPORT_PERIOD, lambda: report(clock.now().nanoseconds))
        while True:
            rclpy.spin_once(node, timeout_sec=0.1)
