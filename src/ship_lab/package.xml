<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ship_lab</name>
  <version>0.1.0</version>
  <description>The laboratory: analyze_bag, compare_laws, convergence, campaigns on Dask, plots, benchmarks, and in-process runs written as bags.</description>
  <maintainer email="maintainers@vf-path-following.invalid">vf-path-following maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>heading_autopilot</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>ship_bags</exec_depend>
  <exec_depend>ship_common</exec_depend>
  <exec_depend>ship_ros</exec_depend>
  <exec_depend>ship_mission</exec_depend>
  <exec_depend>ship_sim</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>vf_guidance</exec_depend>
  <exec_depend>waypoint_manager</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-pyarrow</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>rclpy</test_depend>
  <test_depend>ship_testing</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-rosbags</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
