"""PyBullet simulator of the pushlearn world (physics core and ROS 2 node)."""
