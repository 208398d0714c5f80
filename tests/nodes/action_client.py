"""An rclpy ActionClient that may send requests from one thread while an executor spins it
on another (the node tests' GraphClient: goals from the test, its executor in a thread).

rclpy's ActionClient (Jazzy, rclpy 7.1) sends a goal, cancel or result request first and
registers the sequence number only afterwards. When the executor thread takes the response
in between, it finds no such request, logs "Ignoring unexpected goal response. There may be
more than one action server" and drops it, and the sender waits for ever. Seen in
scripts/reproduce.sh on a loaded machine: a move-to-target runner timed out waiting for
goal acceptance. Here sending-and-registering and handling a response take the same lock,
so a response is only looked up once its request is registered.
"""

import threading

from rclpy.action import ActionClient


class ThreadSafeActionClient(ActionClient):
    """ActionClient whose requests may be sent from a thread other than the executor's."""

    def __init__(self, *args, **kwargs):
        self._registry_lock = threading.RLock()
        super().__init__(*args, **kwargs)

    def send_goal_async(self, goal, feedback_callback=None, goal_uuid=None):
        with self._registry_lock:
            return super().send_goal_async(goal, feedback_callback, goal_uuid)

    def _cancel_goal_async(self, goal_handle):
        with self._registry_lock:
            return super()._cancel_goal_async(goal_handle)

    def _get_result_async(self, goal_handle):
        with self._registry_lock:
            return super()._get_result_async(goal_handle)

    async def execute(self, taken_data):
        with self._registry_lock:
            return await super().execute(taken_data)
