"""Where the model node's actuator commands come from, frame by frame (thesis §5.1.1).

The Python interface of the thesis performs, at every update step, "update the model, get an
action primitive (a fixed one in the Push Task Simulation, §5.2.1, or the model's inverse
answer to a target, §5.3.1), predict, send the action". ``ScriptedRun`` is the fixed
primitive for a number of frames; ``TargetPursuit`` asks the model for the action until the
target is within tolerance (norm of [dx, dy, wrapped dyaw], §5.3.1) or the frame limit is
spent. Neither depends on ROS.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pushlearn_common.plausibility import WORKSPACE_XY

from pushlearn_models.core.state import Action, Target, WorldState, wrap_angle

TRAIN = 0
TEST = 1
ONLINE = 2
MODES = {TRAIN: "train", TEST: "test", ONLINE: "online"}


@dataclass(frozen=True)
class LearningMode:
    """``learn``: update the model from the real stream; ``open_loop``: predict from the
    previous prediction instead of the real state (§5.2.1, test runs; §5.2.4, online)."""

    learn: bool
    open_loop: bool

    @classmethod
    def from_code(cls, code: int) -> LearningMode:
        if code == TRAIN:
            return cls(learn=True, open_loop=False)
        if code == TEST:
            return cls(learn=False, open_loop=True)
        if code == ONLINE:
            return cls(learn=True, open_loop=True)
        raise ValueError(f"unknown mode {code} (known: "
                         + ", ".join(f"{k}={v}" for k, v in MODES.items()) + ")")


class ScriptedRun:
    """A constant action primitive for ``frames`` consecutive frames (§5.2.1), from the
    world state ``start`` = (run, frame) on, within that run only (without ``start``: from
    the first world state it is asked about on, within that one's run)."""

    def __init__(self, action: Action, frames: int, start: tuple[int, int] | None = None):
        if frames <= 0:
            raise ValueError(f"a run needs at least one frame, got {frames}")
        if not all(math.isfinite(v) for v in action.vector):
            raise ValueError(f"action velocity {action.vector} is not finite")
        self.action = action
        self.frames_left = int(frames)
        self.start = start
        self.started = False

    def answers(self, world: WorldState) -> bool:
        """Whether ``world`` gets a command: from the first state of the start run at or
        after the start frame on (states of other runs or older frames are stale)."""
        if self.start is None:
            self.start = (world.run, world.frame)
        run, frame = self.start
        if world.run != run or (not self.started and world.frame < frame):
            return False
        self.started = True
        return True

    def left_behind(self, world: WorldState) -> bool:
        """Whether ``world`` comes from a later run than the one this run has started in:
        the world was reset under it, and what is left of it must not drive the new run."""
        return self.started and world.run != self.start[0]

    @property
    def done(self) -> bool:
        return self.frames_left <= 0

    def next_action(self, world: WorldState) -> Action:
        if self.done:
            raise RuntimeError("scripted run already finished")
        self.frames_left -= 1
        return self.action


def target_errors(world: WorldState, target: Target) -> tuple[float, float, float]:
    """(position error m, |wrapped yaw error| rad, norm of [dx, dy, wrapped dyaw]) — the
    thesis's reach criterion (§5.3.1) with the yaw difference wrapped to (-pi, pi]."""
    obj = world.get(target.object)
    dx, dy = target.x - obj.x, target.y - obj.y
    dyaw = wrap_angle(target.yaw - obj.yaw)
    return (math.hypot(dx, dy), abs(dyaw), math.sqrt(dx * dx + dy * dy + dyaw * dyaw))


def validate_goal(target: Target, tolerance: float, max_frames: int,
                  world: WorldState | None) -> str:
    """Why a move-to-target goal cannot be pursued ('' when it can)."""
    values = {"x": target.x, "y": target.y, "yaw": target.yaw, "tolerance": tolerance}
    bad = [name for name, value in values.items() if not math.isfinite(value)]
    if bad:
        return f"goal {', '.join(bad)} not finite"
    outside = [f"{name} {value:g}" for name, value in (("x", target.x), ("y", target.y))
               if value not in WORKSPACE_XY]
    if outside:  # the simulator refuses to place anything there (pushlearn_common.plausibility)
        return f"goal {', '.join(outside)} outside the workspace {WORKSPACE_XY}"
    if tolerance <= 0:
        return f"tolerance must be > 0, got {tolerance}"
    if max_frames <= 0:
        return f"max_frames must be > 0, got {max_frames}"
    if world is None:
        return "no world state received yet"
    if target.object not in world:
        return (f"unknown object '{target.object}' "
                f"(known: {', '.join(sorted(world.names))})")
    return ""


@dataclass
class PursuitStep:
    """What one frame of a pursuit gives: the command to send (None once finished) and the
    errors of the frame it answers."""

    action: Action | None
    position_error: float
    orientation_error: float
    distance: float
    finished: bool
    reached: bool


class TargetPursuit:
    """Moves ``target.object`` towards the target with the model's inverse side (§5.3)."""

    def __init__(self, target: Target, tolerance: float, max_frames: int):
        self.target = target
        self.tolerance = float(tolerance)
        self.max_frames = int(max_frames)
        self.frames = 0

    def judge(self, world: WorldState) -> PursuitStep:
        """The errors of ``world`` and whether the pursuit ends there (no action)."""
        pos, ori, dist = target_errors(world, self.target)
        reached = dist < self.tolerance
        finished = reached or self.frames >= self.max_frames
        return PursuitStep(None, pos, ori, dist, finished=finished, reached=reached)

    def step(self, world: WorldState, act) -> PursuitStep:
        """Judge ``world`` and, unless finished, get the next action from ``act(world,
        target)``. The frames counter counts the commands sent."""
        judged = self.judge(world)
        if not judged.finished:
            self.frames += 1
            judged.action = act(world, self.target)
        return judged
