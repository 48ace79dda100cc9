#!/usr/bin/env bash
# Builds idl/omni_msgs as an ament package with the real (Debian) rosidl, the
# way colcon would in a ROS 2 workspace, then compiles and runs a C++ program
# against the generated headers.
#
#   build_omni_msgs.sh <omni source dir> <scratch dir> <python>
#
# Steps: test-only builtin_interfaces (test/ros2/builtin_interfaces) ->
# omni_msgs (idl/omni_msgs, unchanged) -> test/ros2/check consumer. The
# test/ros2 prefix also provides the rosidl_default_generators/_runtime
# meta packages Debian does not ship (they only find_package the C/C++
# generators and runtimes).
set -euo pipefail
src=${1:?omni source dir}
scratch=${2:?scratch dir}
py=${3:-/usr/bin/python3}
rm -rf "$scratch"
mkdir -p "$scratch"
prefix="$scratch/install"
export CMAKE_PREFIX_PATH="$prefix:$src/test/ros2"
# The generated libraries are found at run time like in a sourced workspace.
export LD_LIBRARY_PATH="$prefix/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"

step() {  # name source builddir
  local name=$1 source=$2 build=$3
  echo "== $name"
  if ! cmake -S "$source" -B "$build" -G Ninja -DPython3_EXECUTABLE="$py" \
        -DCMAKE_INSTALL_PREFIX="$prefix" >"$build.configure.log" 2>&1; then
    cat "$build.configure.log"; echo "ERROR: configuring $name failed"; exit 1
  fi
  if ! cmake --build "$build" >"$build.build.log" 2>&1; then
    cat "$build.build.log"; echo "ERROR: building $name failed"; exit 1
  fi
}

for tool in cmake ninja; do
  command -v "$tool" >/dev/null || { echo "ERROR: $tool not found"; exit 1; }
done
[ -f /usr/share/rosidl_cmake/cmake/rosidl_cmakeConfig.cmake ] || {
  echo "ERROR: rosidl not installed: apt-get install rosidl-cmake rosidl-generator-c-cpp python3-rosidl ament-cmake"
  exit 1
}

step builtin_interfaces "$src/test/ros2/builtin_interfaces" "$scratch/builtin_interfaces"
cmake --install "$scratch/builtin_interfaces" >/dev/null
step omni_msgs "$src/idl/omni_msgs" "$scratch/omni_msgs"
cmake --install "$scratch/omni_msgs" >/dev/null
# The package must have produced the C and C++ headers for every type.
for t in reference measured_pose state_estimate wheel_command controller_status ground_truth trigger; do
  for ext in h hpp; do
    f="$prefix/include/omni_msgs/omni_msgs/msg/$t.$ext"
    [ -f "$f" ] || { echo "ERROR: rosidl did not generate $f"; exit 1; }
  done
done
step check "$src/test/ros2/check" "$scratch/check"
"$scratch/check/omni_msgs_rosidl_check"
