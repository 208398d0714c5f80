# Complete state of the simulated world at one control frame.
# header.stamp = simulated time; header.frame_id = "world".
std_msgs/Header header
# Control-frame counter within the current run (restarts at 0 on reset).
uint64 frame
# Run id, incremented by every reset.
uint32 run
ModelState[] models
Contact[] contacts

# What the simulator applied to reach this frame from the previous one (appended last: the
# bytes of a message recorded before these fields existed are a prefix of today's, and
# readers take such a message as "not reported").
# applied_status: why the applied action is what it is.
# Not reported (a publisher that does not fill these fields): take the command that answered
# the previous frame as applied.
uint8 APPLIED_UNKNOWN=0
# No step led here: frame 0 of a run, or the awaited frame republished after set_pose.
uint8 APPLIED_NONE=1
# The command that answered the previous frame, as asked.
uint8 APPLIED_ANSWERED=2
# A MOVE faster than the simulator's max_speed: applied_velocity is the capped velocity.
uint8 APPLIED_CAPPED=3
# No command answered the previous frame (lock-step: command_timeout passed with no
# controller matched; realtime: none received yet): the actuator stood still.
uint8 APPLIED_TIMED_OUT=4
# GRAB or RELEASE (not supported by the simulator): the actuator stood still.
uint8 APPLIED_UNSUPPORTED=5
# A MOVE with a non-finite velocity, refused: the actuator stood still.
uint8 APPLIED_NON_FINITE=6
# The step gave an implausible world (not finite, beyond the workspace): the simulator
# restored the state of the previous frame, so nothing moved.
uint8 APPLIED_RESTORED=7
uint8 applied_status
# ActuatorCommand.cmd of the command applied (NOTHING when none was).
uint8 applied_cmd
# Planar actuator velocity applied in the world frame, m/s (z = 0).
geometry_msgs/Vector3 applied_velocity
