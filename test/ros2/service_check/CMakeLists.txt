# Consumer of the rosidl-built rcl_interfaces and lifecycle_msgs, as an rclcpp package would be.
cmake_minimum_required(VERSION 3.16)
project(service_msgs_rosidl_check CXX C)
set(CMAKE_CXX_STANDARD 17)
find_package(rcl_interfaces REQUIRED)
find_package(lifecycle_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)
add_executable(service_msgs_rosidl_check service_msgs_rosidl_check.cpp)
target_link_libraries(service_msgs_rosidl_check ${rcl_interfaces_TARGETS} ${lifecycle_msgs_TARGETS}
                      ${builtin_interfaces_TARGETS})
