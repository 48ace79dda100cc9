# ament package lifecycle_msgs: the .idl files of idl/lifecycle_msgs, which the omni-rbf build feeds to
# fastddsgen, built with the real rosidl. Only for the ros2.service_msgs_rosidl test (Debian's
# rosidl, test/ros2/build_service_msgs.sh): on a ROS 2 machine the distribution's own
# lifecycle_msgs is the one to use, and these files are defined field for field as it is.
cmake_minimum_required(VERSION 3.16)
project(lifecycle_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/State.idl"
  "msg/Transition.idl"
  "msg/TransitionDescription.idl"
  "msg/TransitionEvent.idl"
  "srv/ChangeState.idl"
  "srv/GetAvailableStates.idl"
  "srv/GetAvailableTransitions.idl"
  "srv/GetState.idl"
  DEPENDENCIES builtin_interfaces)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
