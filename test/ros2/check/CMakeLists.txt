# Consumer of the rosidl-built omni_msgs: compiles against the generated C and
# C++ headers exactly as an rclcpp package would (find_package(omni_msgs)).
cmake_minimum_required(VERSION 3.16)
project(omni_msgs_rosidl_check CXX C)
set(CMAKE_CXX_STANDARD 17)
find_package(omni_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)
add_executable(omni_msgs_rosidl_check omni_msgs_rosidl_check.cpp)
# <pkg>_TARGETS is what rosidl's export hooks provide (generator C and C++).
target_link_libraries(omni_msgs_rosidl_check ${omni_msgs_TARGETS} ${builtin_interfaces_TARGETS})
