#!/usr/bin/env bash
# Builds idl/rcl_interfaces and idl/lifecycle_msgs (messages and services) as ament packages
# with the real (Debian) rosidl, as colcon would, then compiles and runs a C++ program that
# checks, against the generated C++ headers, the fields, types and constants of every
# service the omni-rbf nodes serve.
#
#   build_service_msgs.sh <omni source dir> <scratch dir> <python>
set -euo pipefail
src=${1:?omni source dir}
scratch=${2:?scratch dir}
py=${3:-/usr/bin/python3}
rm -rf "$scratch"
mkdir -p "$scratch"
prefix="$scratch/install"
export CMAKE_PREFIX_PATH="$prefix:$src/test/ros2"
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
  cmake --install "$build" >/dev/null
}

[ -f /usr/share/rosidl_cmake/cmake/rosidl_cmakeConfig.cmake ] || {
  echo "ERROR: rosidl not installed: apt-get install rosidl-cmake rosidl-generator-c-cpp python3-rosidl ament-cmake"
  exit 1
}
step builtin_interfaces "$src/test/ros2/builtin_interfaces" "$scratch/builtin_interfaces"
step rcl_interfaces "$src/idl/rcl_interfaces" "$scratch/rcl_interfaces"
step lifecycle_msgs "$src/idl/lifecycle_msgs" "$scratch/lifecycle_msgs"
for f in rcl_interfaces/rcl_interfaces/srv/get_parameters.hpp rcl_interfaces/rcl_interfaces/msg/parameter_event.hpp \
         lifecycle_msgs/lifecycle_msgs/srv/change_state.hpp lifecycle_msgs/lifecycle_msgs/msg/transition_event.hpp; do
  [ -f "$prefix/include/$f" ] || { echo "ERROR: rosidl did not generate $f"; exit 1; }
done
step check "$src/test/ros2/service_check" "$scratch/check"
"$scratch/check/service_msgs_rosidl_check"
