# One contact point between two objects (only published while normal_force > 0).
string object_a
string object_b
# Contact position on object_b, world frame, m.
geometry_msgs/Point position
# Contact normal pointing from object_b towards object_a, world frame.
geometry_msgs/Vector3 normal
# Normal force, N.
float64 normal_force
# Signed contact distance, m (negative = penetration).
float64 distance
