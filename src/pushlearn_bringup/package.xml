<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pushlearn_bringup</name>
  <version>0.1.0</version>
  <description>ROS 2 XML launch files of pushlearn's graphs (demo, push task, move to target), read by ros2 launch.</description>
  <maintainer email="dev@pushlearn.invalid">pushlearn developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>pushlearn_sim</exec_depend>
  <exec_depend>pushlearn_models</exec_depend>
  <exec_depend>pushlearn_bag</exec_depend>
  <exec_depend>launch_xml</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
