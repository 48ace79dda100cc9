# Test-only rosidl_default_generators: Debian packages rosidl's C and C++
# generators but not ROS 2's rosidl_default_generators meta package (whose
# Config only find_package()s the generators so they register themselves as
# rosidl_generate_idl_interfaces extensions). Doing the same here lets
# idl/omni_msgs/CMakeLists.txt stay exactly what a ROS 2 workspace builds.
# Typesupports (fastrtps, introspection) are absent from Debian, so only the
# C and C++ message code is generated.
find_package(rosidl_cmake REQUIRED)
find_package(rosidl_generator_c REQUIRED)
find_package(rosidl_generator_cpp REQUIRED)
set(rosidl_default_generators_FOUND TRUE)
