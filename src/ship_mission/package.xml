<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ship_mission</name>
  <version>0.1.0</version>
  <description>The mission without ROS (pure, no rclpy): scenario assembly and checks, the one control step, the in-process runner (batch_run), the numpy fleet, the time series and the metrics.</description>
  <maintainer email="maintainers@vf-path-following.invalid">vf-path-following maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>ship_navsat</exec_depend>
  <exec_depend>heading_autopilot</exec_depend>
  <exec_depend>ship_common</exec_depend>
  <exec_depend>ship_sim</exec_depend>
  <exec_depend>vf_guidance</exec_depend>
  <exec_depend>waypoint_manager</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- optional: the compiled fleet (ship_mission.compiled_fleet); the numpy fleet runs without it -->
  <exec_depend>python3-jax-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
