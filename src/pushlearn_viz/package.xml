<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pushlearn_viz</name>
  <version>0.1.0</version>
  <description>Live view of the pushlearn graph in a browser: a Foxglove WebSocket bridge.</description>
  <maintainer email="dev@pushlearn.invalid">pushlearn developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>pushlearn_common</exec_depend>
  <exec_depend>pushlearn_bag</exec_depend>
  <exec_depend>pushlearn_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
