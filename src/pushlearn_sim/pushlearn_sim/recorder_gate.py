"""Recorder in the loop: a lock-step simulator that does not outrun its recorder.

With sim_node's ``wait_for_recorder:=true`` the simulator steps past a frame only while the
recorder (pushlearn_bag recorder with ``progress:=true``, which reports on
``recorder_progress`` every world state it has written) is less than ``WINDOW`` frames
behind: the command that answers frame k is held until the recorder has written the frame
published ``WINDOW`` - 1 frames before k (counted in the order the simulator left them,
across resets). The commands and predictions of a frame come from the model node, which
cannot answer a frame before the simulator has published it, so the recorder's lag stays
below ``WINDOW`` + 1 messages on every topic: well inside the smallest queue on the way (the
model node's publishers and the simulator's keep 1,000 messages, the recorder's
subscriptions 1,000), so nothing is ever dropped, and what is still queued when it stops is
drained into the bag. Acknowledging the world states alone therefore suffices. A window
instead of a strict hand-shake keeps the recorder off the critical path while it keeps up.

While a recorder publishes progress (is matched) the simulator keeps waiting, with a warning
every ``WAIT_WARNING_PERIOD`` s. With no recorder matched (none started yet, or it died) it
steps without one; frames stepped so after a recorder had been seen are counted and warned
about, so a bag that misses them says so in the simulator's log.
"""

from __future__ import annotations

import time
from collections import OrderedDict

from pushlearn_common.recorder_progress import PROGRESS_QOS, PROGRESS_TOPIC

from pushlearn_msgs.msg import RecorderProgress

WAIT_WARNING_PERIOD = 2.0  # s of wall time
WINDOW = 50  # frames the recorder may lag behind (< the model node's queue depth of 1,000)


class RecorderGate:
    """Decides whether lock-step may step past the current frame; ``step(velocity)`` is
    called for a held command once the recorder has the frame."""

    def __init__(self, node, enabled: bool, step, window: int = WINDOW):
        if window < 1:
            raise ValueError(f"the recorder window must be >= 1 frame, got {window}")
        self.node, self.enabled, self._step, self.window = node, bool(enabled), step, window
        self.sequence: OrderedDict = OrderedDict()  # (run, frame) left -> its position
        self.recorded = -1  # position of the newest frame the recorder reported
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

    def _position(self) -> int:
        """Position of the current frame in the order the simulator leaves frames."""
        key = (self.node.world.run, self.node.world.frame)
        if key not in self.sequence:
            last = next(reversed(self.sequence.values()), -1)
            self.sequence[key] = last + 1
            while len(self.sequence) > 4 * self.window:
                self.sequence.popitem(last=False)
        return self.sequence[key]

    def _has_frame(self) -> bool:
        """Whether the recorder is less than ``window`` frames behind the current one."""
        return self._position() - self.recorded < self.window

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
        key = (int(msg.run), int(msg.frame))
        if key == (self.node.world.run, self.node.world.frame):
            self._position()  # recorded before its command arrived: give it its position
        position = self.sequence.get(key)
        if position is not None:  # else a frame this gate never left (before it counted)
            self.recorded = max(self.recorded, position)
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
                    f"waiting {now - self.held_since:.1f} s for the recorder, "
                    f"{self._position() - self.recorded} frames behind frame {world.frame} of "
                    f"run {world.run} (wait_for_recorder)")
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
