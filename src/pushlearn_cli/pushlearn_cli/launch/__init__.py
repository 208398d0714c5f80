"""`ros2 launch` on installs without the launch packages: ROS 2 XML launch files read into
process descriptions (launch_xml.py, substitutions.py) and run (processes.py)."""
