"""The recorder's spin loop ends cleanly when a signal shuts the context down while a
callback is using the node (seen as a traceback from ``create_subscription`` when SIGTERM hit
the recorder during topic discovery)."""

import pytest
import rclpy
from pushlearn_bag.recorder import spin
from rclpy.node import Node
from std_msgs.msg import String


class ShutsDownInCallback(Node):
    """A timer that shuts the context down (as rclpy's signal handler does) and then
    subscribes, like the recorder's discovery timer."""

    def __init__(self):
        super().__init__("shutdown_in_callback")
        self.create_timer(0.01, self.discover)
        self.drained = 0
        self.write_error = None

    def discover(self):
        rclpy.shutdown()
        self.create_subscription(String, "late_topic", lambda msg: None, 10)

    def drain(self):
        self.drained += 1


def test_spin_returns_when_the_context_is_shut_down_inside_a_callback(ros_domain):
    rclpy.init()
    node = ShutsDownInCallback()
    try:
        spin(node)  # no RCLError
        assert not rclpy.ok()
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def test_other_rcl_errors_still_propagate(ros_domain):
    rclpy.init()
    node = Node("bad_subscriber")

    def subscribe_with_an_invalid_name():
        node.create_subscription(String, "", lambda msg: None, 10)  # invalid topic name

    node.create_timer(0.01, subscribe_with_an_invalid_name)
    node.drain = lambda: None
    node.write_error = None
    try:
        with pytest.raises(Exception, match="topic"):
            spin(node)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
