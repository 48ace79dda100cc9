# An out-of-tree component library: builds against an installed omni
# (cmake -DCMAKE_PREFIX_PATH=<omni prefix>), docs/components.md.
cmake_minimum_required(VERSION 3.20)
project(my_pid_component LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(omni REQUIRED)
omni_add_component(my_pid SOURCES pid_component.cpp)
