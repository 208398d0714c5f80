"""What a model learns from two consecutive frames: only what happened (thesis §3.1).

A transition (before, action, after) teaches a model what ``action`` does to the world. The
command a model sent is not always what moved the world: the simulator caps a MOVE at its
``max_speed``, stops the actuator for GRAB and RELEASE (unsupported) and for non-finite
velocities, and steps with zero velocity when no command answered the frame in time. Where
the world state says what was applied (``WorldState.applied``), ``learnable_action`` decides
which action the transition is learned with, or that it is not learned at all:

- answered MOVE or NOTHING: learned with the applied action (for NOTHING: zero velocity, the
  actuator stood still — what happened);
- capped MOVE: learned with the capped velocity, counted ``capped``;
- applied differs from the command the learner knew (another controller's command, a NOTHING
  sent with a velocity): learned with the applied action, counted ``other_action`` — the
  applied action is what moved the world, so the transition is a true interaction;
- timed out, GRAB / RELEASE, non-finite, restored (the step gave an implausible world and
  the simulator put the previous state back), no step (frame 0, a republished frame), or an
  answered command of another kind: not learned, counted ``not_applied`` (the actuator was
  stopped for a reason no push explains; learning it as zero velocity would teach the
  models frames no command of theirs caused).

Where the world state does not say (a publisher that does not fill the fields, a bag
recorded before they existed), the command that answered the frame before counts, as it did
before the simulator reported what it applied. The model node, the offline evaluation and the
bag replay all learn through this rule.
"""

from __future__ import annotations

from dataclasses import dataclass

from pushlearn_common.applied_status import APPLIED_ANSWERED, APPLIED_CAPPED

from .state import CMD_MOVE, CMD_NOTHING, Action, WorldState

CAPPED = "capped"
OTHER_ACTION = "other_action"
NOT_APPLIED = "not_applied"
COUNTERS = (CAPPED, OTHER_ACTION, NOT_APPLIED)


@dataclass(frozen=True)
class Learnable:
    """The action a transition is learned with (None: not learned) and the counter it adds
    to (one of ``COUNTERS``; empty when the applied action is the command)."""

    action: Action | None
    counter: str = ""


def learnable_action(commanded: Action | None, after: WorldState) -> Learnable:
    """What the transition into ``after`` is learned with, given the command the learner knows
    answered the frame before (None: none known)."""
    applied = after.applied
    if applied is None:
        return Learnable(commanded)
    action = applied.action
    if applied.status not in (APPLIED_ANSWERED, APPLIED_CAPPED) \
            or action.cmd not in (CMD_MOVE, CMD_NOTHING):
        return Learnable(None, NOT_APPLIED)
    if applied.status == APPLIED_CAPPED:
        return Learnable(action, CAPPED)
    if commanded is not None and commanded != action:
        return Learnable(action, OTHER_ACTION)
    return Learnable(action)
