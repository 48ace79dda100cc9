# ament package rcl_interfaces: the .idl files of idl/rcl_interfaces, which the omni-rbf build feeds to
# fastddsgen, built with the real rosidl. Only for the ros2.service_msgs_rosidl test (Debian's
# rosidl, test/ros2/build_service_msgs.sh): on a ROS 2 machine the distribution's own
# rcl_interfaces is the one to use, and these files are defined field for field as it is.
cmake_minimum_required(VERSION 3.16)
project(rcl_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/FloatingPointRange.idl"
  "msg/IntegerRange.idl"
  "msg/ListParametersResult.idl"
  "msg/Parameter.idl"
  "msg/ParameterDescriptor.idl"
  "msg/ParameterEvent.idl"
  "msg/ParameterType.idl"
  "msg/ParameterValue.idl"
  "msg/SetParametersResult.idl"
  "srv/DescribeParameters.idl"
  "srv/GetParameterTypes.idl"
  "srv/GetParameters.idl"
  "srv/ListParameters.idl"
  "srv/SetParameters.idl"
  "srv/SetParametersAtomically.idl"
  DEPENDENCIES builtin_interfaces)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
