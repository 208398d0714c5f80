"""The ros2 command subset pushlearn needs on installs without ros2cli."""
