"""A small node the CLI tests talk to: publishes /probe/chatter (std_msgs/String, 10 Hz),
prints what arrives on /probe/inbox, serves /probe/trigger (std_srvs/Trigger) and the
action /probe/move (pushlearn_msgs/MoveToTarget: two feedbacks, then succeeds).

Usage: python probe_node.py [--ros-args ...]
"""

import sys

import rclpy
from rclpy.action import ActionServer
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from std_msgs.msg import String
from std_srvs.srv import Trigger

from pushlearn_msgs.action import MoveToTarget


class ProbeNode(Node):
    def __init__(self):
        super().__init__("probe")
        self.declare_parameter("greeting", "hello: probe")
        self.calls = 0
        self.chatter = self.create_publisher(String, "/probe/chatter", 10)
        self.create_timer(0.1, self._publish)
        self.create_subscription(String, "/probe/inbox", self._on_inbox, 10)
        self.create_service(Trigger, "/probe/trigger", self._on_trigger)
        self.action_server = ActionServer(self, MoveToTarget, "/probe/move", self._execute)
        print("probe ready", flush=True)

    def _publish(self):
        self.chatter.publish(String(data=self.get_parameter("greeting").value))

    def _on_inbox(self, message):
        print(f"inbox: {message.data}", flush=True)

    def _on_trigger(self, request, response):
        self.calls += 1
        response.success = True
        response.message = f"call {self.calls}"
        return response

    def _execute(self, goal_handle):
        goal = goal_handle.request
        for frame in (1, 2):
            goal_handle.publish_feedback(MoveToTarget.Feedback(
                frame=frame, position_error=goal.x / frame, orientation_error=0.0))
        goal_handle.succeed()
        return MoveToTarget.Result(reached=True, frames=2, position_error=0.001,
                                   message=f"reached {goal.object}")


def main():
    rclpy.init(args=sys.argv)
    node = ProbeNode()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
