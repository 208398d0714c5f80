<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>pushlearn_common</name>
  <version>0.1.0</version>
  <description>What every pushlearn node shares: wire format, node plumbing, plausibility bounds.</description>
  <maintainer email="dev@pushlearn.invalid">pushlearn developers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
