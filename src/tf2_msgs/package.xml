<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.12</version>
  <description>Stand-in for ROS 2 Jazzy's tf2_msgs with its one message TFMessage, for a workspace built from the PyPI wheels, which have none; a full ROS install uses its own (docs/actions_and_frames.md).</description>
  <maintainer email="maintainers@vf-path-following.invalid">vf-path-following maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>geometry_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
