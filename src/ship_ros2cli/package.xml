<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ship_ros2cli</name>
  <version>0.1.0</version>
  <description>The daily ros2 verbs (topic, node, param, service, lifecycle, bag info) for the minimal ros2 front end tools/ros2; a tool for people, no vessel depends on it.</description>
  <maintainer email="maintainers@vf-path-following.invalid">vf-path-following maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ship_ros</exec_depend>
  <exec_depend>python3-mcap</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>std_msgs</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
