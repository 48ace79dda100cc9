#!/usr/bin/env bash
# Builds idl/omni_msgs as an ament package with the real (Debian) rosidl, the
# way colcon would in a ROS 2 workspace, then compiles and runs a C++ program
# against the generated headers.
#
#   build_omni_msgs.sh <omni source dir> <scratch dir> <python>
#
# Steps: test-only builtin_interfaces (test/ros2/builtin_interfaces) ->
# omni_msgs (idl/omni_msgs, unchanged) -> test/ros2/check consumer.
. "$(dirname "${BASH_SOURCE[0]}")/rosidl_workspace.sh" "$@"

step builtin_interfaces "$src/test/ros2/builtin_interfaces" "$scratch/builtin_interfaces"
step omni_msgs "$src/idl/omni_msgs" "$scratch/omni_msgs"
# The package must have produced the C and C++ headers for every type.
for t in reference measured_pose state_estimate wheel_command controller_status ground_truth trigger; do
  for ext in h hpp; do
    f="$prefix/include/omni_msgs/omni_msgs/msg/$t.$ext"
    [ -f "$f" ] || { echo "ERROR: rosidl did not generate $f"; exit 1; }
  done
done
step check "$src/test/ros2/check" "$scratch/check"
"$scratch/check/omni_msgs_rosidl_check"
