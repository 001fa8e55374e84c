<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>waypoint_manager</name>
  <version>0.1.0</version>
  <description>Waypoint manager: straight legs with circle of acceptance and a cubic Hermite spline path, projection theta* (eqs. 1-7).</description>
  <maintainer email="maintainers@vf-path-following.invalid">vf-path-following maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ship_common</exec_depend>
  <exec_depend>ship_ros</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>vf_guidance</exec_depend>
  <exec_depend>vf_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>rcl_interfaces</test_depend>
  <test_depend>ship_testing</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
