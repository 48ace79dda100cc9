<?xml version="1.0"?>
<package format="3">
  <!-- Test-only stand-in for ROS 2's builtin_interfaces (this machine has
       Debian's rosidl but no ROS 2 distribution). Time and Duration are
       field-for-field what ROS 2 defines. -->
  <name>builtin_interfaces</name>
  <version>0.0.0</version>
  <description>Test-only builtin_interfaces (Time, Duration) for the omni_msgs rosidl build test.</description>
  <maintainer email="omni-rbf@example.invalid">omni-rbf</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
