# Test-only rosidl_default_runtime (see ../rosidl_default_generators): ROS 2's
# meta package pulls in the runtime libraries generated code links against;
# Debian has the C and C++ runtimes only.
find_package(rosidl_runtime_c REQUIRED)
find_package(rosidl_runtime_cpp REQUIRED)
set(rosidl_default_runtime_FOUND TRUE)
