#!/usr/bin/env bash
# Builds idl/rcl_interfaces and idl/lifecycle_msgs (messages and services) as ament packages
# with the real (Debian) rosidl, as colcon would, then compiles and runs a C++ program that
# checks, against the generated C++ headers, the fields, types and constants of every
# service the omni-rbf nodes serve.
#
#   build_service_msgs.sh <omni source dir> <scratch dir> <python>
. "$(dirname "${BASH_SOURCE[0]}")/rosidl_workspace.sh" "$@"

step builtin_interfaces "$src/test/ros2/builtin_interfaces" "$scratch/builtin_interfaces"
step rcl_interfaces "$src/idl/rcl_interfaces" "$scratch/rcl_interfaces"
step lifecycle_msgs "$src/idl/lifecycle_msgs" "$scratch/lifecycle_msgs"
for f in rcl_interfaces/rcl_interfaces/srv/get_parameters.hpp rcl_interfaces/rcl_interfaces/msg/parameter_event.hpp \
         lifecycle_msgs/lifecycle_msgs/srv/change_state.hpp lifecycle_msgs/lifecycle_msgs/msg/transition_event.hpp; do
  [ -f "$prefix/include/$f" ] || { echo "ERROR: rosidl did not generate $f"; exit 1; }
done
step check "$src/test/ros2/service_check" "$scratch/check"
"$scratch/check/service_msgs_rosidl_check"
