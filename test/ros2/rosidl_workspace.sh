# Sourced by build_omni_msgs.sh and build_service_msgs.sh: a scratch ament workspace built
# with the real (Debian) rosidl, the way colcon would in a ROS 2 workspace.
#
#   . rosidl_workspace.sh <omni source dir> <scratch dir> <python>
#
# Sets src, scratch, py and prefix (the install prefix), and defines
#   step NAME SOURCE BUILD_DIR   configure, build and install one package into $prefix
#                                (its logs are printed only when it fails)
# The test/ros2 prefix provides the test-only builtin_interfaces and the
# rosidl_default_generators/_runtime meta packages Debian does not ship (they only
# find_package the C/C++ generators and runtimes).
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
  cmake --install "$build" >/dev/null
}

for tool in cmake ninja; do
  command -v "$tool" >/dev/null || { echo "ERROR: $tool not found"; exit 1; }
done
[ -f /usr/share/rosidl_cmake/cmake/rosidl_cmakeConfig.cmake ] || {
  echo "ERROR: rosidl not installed: apt-get install rosidl-cmake rosidl-generator-c-cpp python3-rosidl ament-cmake"
  exit 1
}
