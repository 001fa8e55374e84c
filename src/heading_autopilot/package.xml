<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>heading_autopilot</name>
  <version>0.1.0</version>
  <description>Sliding-mode heading autopilot on a Nomoto model (eqs. 20-24) with a third-order reference filter.</description>
  <maintainer email="maintainers@vf-path-following.invalid">vf-path-following maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ship_common</exec_depend>
  <exec_depend>ship_ros</exec_depend>
  <exec_depend>std_msgs</exec_depend>

  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>lifecycle_msgs</test_depend>
  <test_depend>ship_testing</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
