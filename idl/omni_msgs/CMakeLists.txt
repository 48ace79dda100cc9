# ament package omni_msgs: build the omni-rbf wire types in a ROS 2 workspace.
#
#   cd ~/ws/src && ln -s /path/to/omni-rbf/idl/omni_msgs . && cd .. && colcon build --packages-select omni_msgs
#
# The .idl files are the ones the omni-rbf build itself compiles with
# fastddsgen (single source of the wire types; DESIGN.md "Wire contract").
# rosidl accepts .idl directly, so no .msg copies exist. The omni-rbf CMake
# build never adds this directory; it is only for ament/colcon (and for the
# ros2.omni_msgs_rosidl test, which builds it with Debian's rosidl).
cmake_minimum_required(VERSION 3.16)
project(omni_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Reference.idl"
  "msg/MeasuredPose.idl"
  "msg/StateEstimate.idl"
  "msg/WheelCommand.idl"
  "msg/ControllerStatus.idl"
  "msg/GroundTruth.idl"
  "msg/Trigger.idl"
  "msg/HardwareStatus.idl"
  DEPENDENCIES builtin_interfaces)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
