<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ship_testing</name>
  <version>0.1.0</version>
  <description>Test support only (not for a vessel): the in-process node-test harness on a claimed ROS_DOMAIN_ID.</description>
  <maintainer email="maintainers@vf-path-following.invalid">vf-path-following maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ship_common</exec_depend>
  <exec_depend>ship_ros</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
