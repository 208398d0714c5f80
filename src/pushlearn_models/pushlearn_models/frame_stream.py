"""Which incoming world states a model may learn from (thesis §3.1, Fig. 3.1; §5.2.1).

The model node sees a stream of world states. Most frames continue the previous one and
form an interaction the model learns from; some start a new episode (a reset gives a new run
id or restarts the frame counter, ``set_pose`` teleports an object: a jump no push could
cause); some replace the frame before them (in lock-step the simulator republishes the frame
it waits for after ``set_pose``: the command for that frame then acts on the new poses); some
must be refused (an identical copy of the last frame, or a frame older than it).
``FrameStream`` makes that decision for every frame; it has no ROS dependency.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from pushlearn_models.core.state import WorldState, wrap_angle


class Verdict(Enum):
    CONTINUE = "continue"  # follows the previous frame: (previous, action, frame) is learnable
    NEW_EPISODE = "new_episode"  # first frame, reset, restarted/skipped counter or teleport
    REPLACE = "replace"  # the awaited frame republished with other content (after set_pose)
    REJECT = "reject"  # repeated (identical) or out-of-order frame


@dataclass(frozen=True)
class FrameDecision:
    verdict: Verdict
    reason: str = ""


@dataclass(frozen=True)
class JumpLimits:
    """Largest per-frame change a push can cause. The actuator moves at most
    ``max_speed`` (0.5 m/s, §4.1.2) for one 0.01 s frame, i.e. 5 mm; anything ten times that
    far is a teleport."""

    max_translation: float = 0.05  # m per frame
    max_rotation: float = 0.5  # rad per frame

    def __post_init__(self):
        if not (self.max_translation > 0 and self.max_rotation > 0):
            raise ValueError(f"jump limits must be positive, got {self}")


def largest_jump(previous: WorldState, current: WorldState) -> tuple[str, float, float]:
    """(object, translation m, |wrapped rotation| rad) of the object that moved the most
    between two frames; objects present in only one of them count as an infinite jump."""
    worst = ("", 0.0, 0.0)
    if set(previous.names) != set(current.names):
        changed = sorted(set(previous.names) ^ set(current.names))
        return (changed[0], math.inf, math.inf)
    for obj in current.objects:
        before = previous.get(obj.name)
        moved = math.hypot(obj.x - before.x, obj.y - before.y)
        turned = abs(wrap_angle(obj.yaw - before.yaw))
        if moved > worst[1] or turned > worst[2]:
            worst = (obj.name, max(moved, worst[1]), max(turned, worst[2]))
    return worst


class FrameStream:
    """Tracks the last accepted frame and classifies each new one."""

    def __init__(self, limits: JumpLimits | None = None):
        self.limits = limits or JumpLimits()
        self.last: WorldState | None = None

    def classify(self, world: WorldState) -> FrameDecision:
        """Decide about ``world``."""
        last = self.last
        if last is None:
            return FrameDecision(Verdict.NEW_EPISODE, "first frame")
        if world.run != last.run:
            return FrameDecision(Verdict.NEW_EPISODE, f"run {last.run} -> {world.run}")
        if world.frame == last.frame:
            if world == last:
                return FrameDecision(Verdict.REJECT, f"frame {world.frame} repeated")
            return FrameDecision(Verdict.REPLACE, f"frame {world.frame} republished")
        if world.frame == 0:
            return FrameDecision(Verdict.NEW_EPISODE, f"frame counter restarted in run {world.run}")
        if world.frame < last.frame:
            return FrameDecision(Verdict.REJECT,
                                 f"frame {world.frame} is older than frame {last.frame}")
        if world.frame != last.frame + 1:
            return FrameDecision(Verdict.NEW_EPISODE,
                                 f"frames {last.frame + 1}..{world.frame - 1} missing")
        name, moved, turned = largest_jump(last, world)
        if moved > self.limits.max_translation or turned > self.limits.max_rotation:
            return FrameDecision(Verdict.NEW_EPISODE,
                                 f"'{name}' jumped {moved:.3f} m / {turned:.3f} rad in one frame")
        return FrameDecision(Verdict.CONTINUE)

    def accept(self, world: WorldState) -> None:
        """Make ``world`` the frame the next one is compared with."""
        self.last = world
