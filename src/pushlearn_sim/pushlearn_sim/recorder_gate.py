"""Recorder in the loop: a lock-step simulator that does not outrun its recorder.

With sim_node's ``wait_for_recorder:=true`` the command that answers frame k is applied only
once the recorder (pushlearn_bag recorder with ``progress:=true``) has reported frame k of
the current run written on ``recorder_progress``. Until then the command is held. The
commands and predictions that answer frame k come from the model node, which cannot answer
frame k + 1 before the simulator has published it, so the recorder's lag on every topic stays
below two frames: its queues (1,000 messages deep) never overflow, and what is still queued
when it stops is drained into the bag. Zero loss therefore follows from acknowledging the
world state alone.

While a recorder publishes progress (is matched) the simulator keeps waiting, with a warning
every ``WAIT_WARNING_PERIOD`` s. With no recorder matched (none started yet, or it died) it
steps without one; frames stepped so after a recorder had been seen are counted and warned
about, so a bag that misses them says so in the simulator's log.
"""

from __future__ import annotations

import time

from rclpy.qos import QoSProfile, ReliabilityPolicy

from pushlearn_msgs.msg import RecorderProgress

PROGRESS_TOPIC = "recorder_progress"
PROGRESS_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
WAIT_WARNING_PERIOD = 2.0  # s of wall time


class RecorderGate:
    """Decides whether lock-step may step past the current frame; ``step(velocity)`` is
    called for a held command once the recorder has the frame."""

    def __init__(self, node, enabled: bool, step):
        self.node, self.enabled, self._step = node, bool(enabled), step
        self.recorded: tuple[int, int] | None = None  # (run, frame) last reported
        self.held = None  # the velocity waiting for the recorder
        self.held_since = self.warned_at = 0.0
        self.seen_recorder = False
        self.unrecorded = 0  # frames stepped without a recorder after one had been seen
        self.subscription = node.create_subscription(
            RecorderProgress, PROGRESS_TOPIC, self.on_progress, PROGRESS_QOS) \
            if self.enabled else None

    def _recorder_matched(self) -> bool:
        matched = self.subscription.get_publisher_count() > 0
        self.seen_recorder |= matched
        return matched

    def _has_frame(self) -> bool:
        world = self.node.world
        return self.recorded is not None and self.recorded >= (world.run, world.frame)

    def allows(self, velocity) -> bool:
        """True: step now. False: ``velocity`` is held until the recorder has the frame."""
        if not self.enabled:
            return True
        if not self._recorder_matched():
            self._count_unrecorded()
            return True
        if self._has_frame():
            return True
        self.held, self.held_since = velocity, time.monotonic()
        self.warned_at = self.held_since
        return False

    def on_progress(self, msg: RecorderProgress):
        self.recorded = (int(msg.run), int(msg.frame))
        self.release()

    def release(self):
        """Step with the held command once allowed (also called by the lock-step watchdog,
        which notices a recorder that went away); warns while the wait lasts."""
        if self.held is None:
            return
        if self._recorder_matched() and not self._has_frame():
            now = time.monotonic()
            if now - self.warned_at >= WAIT_WARNING_PERIOD:
                self.warned_at = now
                world = self.node.world
                self.node.get_logger().warning(
                    f"waiting {now - self.held_since:.1f} s for the recorder to write frame "
                    f"{world.frame} of run {world.run} (wait_for_recorder)")
            return
        velocity, self.held = self.held, None
        if not self._recorder_matched():
            self._count_unrecorded()
        self._step(velocity)

    def drop(self):
        """Forget a held command (the world was reset)."""
        self.held = None

    def _count_unrecorded(self):
        if not self.seen_recorder:
            return
        self.unrecorded += 1
        now = time.monotonic()
        if self.unrecorded == 1 or now - self.warned_at >= WAIT_WARNING_PERIOD:
            self.warned_at = now
            self.node.get_logger().warning(
                f"no recorder publishes {PROGRESS_TOPIC}: stepping without it "
                f"({self.unrecorded} frames so far)")
