# State of one object in the world (thesis Table A.1).
uint8 SHAPE_SPHERE=0
uint8 SHAPE_BOX=1

string name
uint32 id
bool is_static
uint8 shape
# Sphere: x = radius. Box: full extents along the body axes. Metres.
geometry_msgs/Vector3 scale
# Pose in the world frame (REP-103: x forward, y left, z up).
geometry_msgs/Pose pose
# Linear velocity in the world frame, m/s.
geometry_msgs/Vector3 lin_vel
# Angular velocity in the world frame, rad/s.
geometry_msgs/Vector3 ang_vel
