"""Why the action the simulator applied to reach a frame is what it is.

The values of ``pushlearn_msgs/WorldState.applied_status`` (its constants), held once for the
wire format (``pushlearn_common.cdr``), the simulator node and the learning core
(``pushlearn_models.core.state``), which must not import the message package.
"""

APPLIED_UNKNOWN = 0  # not reported: the command that answered the previous frame counts
APPLIED_NONE = 1  # no step led here: frame 0 of a run, the awaited frame republished
APPLIED_ANSWERED = 2  # the command that answered the previous frame, as asked
APPLIED_CAPPED = 3  # a MOVE above max_speed, scaled down to it
APPLIED_TIMED_OUT = 4  # no command answered the previous frame: the actuator stood still
APPLIED_UNSUPPORTED = 5  # GRAB or RELEASE: the actuator stood still
APPLIED_NON_FINITE = 6  # a MOVE with a non-finite velocity, refused: the actuator stood still
APPLIED_RESTORED = 7  # the step gave an implausible world: the previous state was restored

STATUS_NAMES = {APPLIED_UNKNOWN: "unknown", APPLIED_NONE: "none",
                APPLIED_ANSWERED: "answered", APPLIED_CAPPED: "capped",
                APPLIED_TIMED_OUT: "timed out", APPLIED_UNSUPPORTED: "unsupported",
                APPLIED_NON_FINITE: "non-finite", APPLIED_RESTORED: "restored"}

# The statuses a world state reports (every one but APPLIED_UNKNOWN).
REPORTED_STATUSES = tuple(status for status in STATUS_NAMES if status != APPLIED_UNKNOWN)
