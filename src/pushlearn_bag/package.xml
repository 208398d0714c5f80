<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pushlearn_bag</name>
  <version>0.1.0</version>
  <description>rosbag2-compatible MCAP recorder, player and offline bag reader.</description>
  <maintainer email="dev@pushlearn.invalid">pushlearn developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>pushlearn_common</exec_depend>
  <exec_depend>pushlearn_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
