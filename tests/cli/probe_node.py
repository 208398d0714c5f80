"""A small node the CLI tests talk to: publishes /probe/chatter (std_msgs/String, 10 Hz),
prints what arrives on /probe/inbox, serves /probe/trigger (std_srvs/Trigger) and the
action /probe/move (pushlearn_msgs/MoveToTarget): with max_frames 0 two feedbacks, then
success; otherwise feedback every 50 ms until max_frames or a cancel request.

Usage: python probe_node.py [--ros-args ...]
"""

import sys
import time

import rclpy
from rclpy.action import ActionServer, CancelResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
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
        self.action_server = ActionServer(
            self, MoveToTarget, "/probe/move", self._execute,
            cancel_callback=lambda _: CancelResponse.ACCEPT,
            callback_group=ReentrantCallbackGroup())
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
        if goal.max_frames == 0:
            for frame in (1, 2):
                goal_handle.publish_feedback(MoveToTarget.Feedback(
                    frame=frame, position_error=goal.x / frame, orientation_error=0.0))
            goal_handle.succeed()
            return MoveToTarget.Result(reached=True, frames=2, position_error=0.001,
                                       message=f"reached {goal.object}")
        frame = 0
        while frame < goal.max_frames and not goal_handle.is_cancel_requested:
            frame += 1
            goal_handle.publish_feedback(MoveToTarget.Feedback(frame=frame))
            time.sleep(0.05)
        if goal_handle.is_cancel_requested:
            goal_handle.canceled()
            print(f"goal canceled after {frame} frames", flush=True)
            return MoveToTarget.Result(frames=frame, message="canceled")
        goal_handle.abort()
        return MoveToTarget.Result(frames=frame, message="frame limit")


def main():
    rclpy.init(args=sys.argv)
    node = ProbeNode()
    try:
        rclpy.spin(node, executor=MultiThreadedExecutor())
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
