# Command for the actuator (thesis §4.1.2).
uint8 NOTHING=0
uint8 MOVE=1
uint8 GRAB=2
uint8 RELEASE=3

std_msgs/Header header
uint8 cmd
# MOVE: planar velocity in the world frame, m/s (z ignored).
geometry_msgs/Vector3 direction
# The world-state frame this command answers (lock-step mode).
uint64 frame
