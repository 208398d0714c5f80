"""`ros2 topic hz <topic>`: the receive rate of a topic, printed once per second."""

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.qos import qos_profile_sensor_data

from pushlearn_cli.graph import CliNode, discovered_topic_type, expand_name
from pushlearn_cli.interface_types import import_interface
from pushlearn_cli.rate_statistics import (
    DEFAULT_WINDOW_SIZE,
    RateStatistics,
    format_statistics,
)
from pushlearn_cli.verbs import Verb
from pushlearn_cli.verbs.topic_watch import add_window_argument


def _add_arguments(parser):
    parser.add_argument("topic_name", help="Name of the ROS topic to listen to (e.g. '/chatter')")
    add_window_argument(parser, DEFAULT_WINDOW_SIZE,
                        "window size, in # of messages, for calculating rate")
    parser.add_argument("--wall-time", action="store_true",
                        help="calculates rate using wall time which can be helpful when clock "
                             "is not published during simulation")


def _main(args):
    statistics = RateStatistics(args.window)
    with CliNode("hz") as node:
        topic = expand_name(node, args.topic_name)
        message_class = import_interface(discovered_topic_type(node, topic, float("inf")), "msg")
        clock = Clock(clock_type=ClockType.STEADY_TIME) if args.wall_time else node.get_clock()

        def on_message(_serialized):
            if statistics.add(clock.now().nanoseconds):
                print("time has reset, resetting counters", flush=True)

        def on_timer():
            report = statistics.report()
            if report is not None:
                print(format_statistics(report), flush=True)

        node.create_subscription(message_class, topic, on_message, qos_profile_sensor_data,
                                 raw=True)
        node.create_timer(1.0, on_timer)
        while True:
            rclpy.spin_once(node, timeout_sec=0.1)


HZ = Verb("Print the average publishing rate to screen", _add_arguments, _main)
