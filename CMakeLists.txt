cmake_minimum_required(VERSION 3.20)
project(omni_rbf VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(OMNI_BUILD_TESTS "Build the GoogleTest suite" ON)
option(OMNI_BUILD_BENCHMARKS "Build the Google Benchmark executables" ON)
option(OMNI_WITH_DDS "Build the Fast DDS middleware, components and graph tools" ON)
option(OMNI_WITH_PYTHON "Build the native module omni_native and test the Python tools" ON)
option(OMNI_WITH_INTEROP "Test against a second DDS vendor (Cyclone DDS)" ON)
option(OMNI_WITH_ROSIDL "Test idl/omni_msgs with ROS 2's rosidl" ON)
option(OMNI_WITH_NODE "Test recordings and IDL with Foxglove's npm packages (Node.js)" ON)
# The libraries a component links against (algorithms, scenario, middleware with the message
# type support, runtime) are shared, so that a component library loaded at run time
# (omni container --load) uses the one registry, executor and type support of the process.
option(OMNI_SHARED_LIBS "Build the component-facing libraries as shared libraries" ON)
if(OMNI_SHARED_LIBS)
  set(OMNI_LIBRARY_TYPE SHARED)
  # Each library binds calls to its own functions when it is linked, so the dynamic loader
  # resolves (and walks the process's libraries for) only the symbols that cross a library
  # (cmake/OmniStartup.cmake). The code is compiled as for a static library (-fPIC, no
  # -fno-semantic-interposition: with it GCC laid out the plant's rk4 step differently, 19 %
  # more instructions per call, and the logs' bits do not depend on it either way).
  add_link_options("$<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,SHARED_LIBRARY>:LINKER:-Bsymbolic-functions>")
else()
  set(OMNI_LIBRARY_TYPE STATIC)
endif()

# Debian's /usr/bin/python3 carries numpy and matplotlib; the python3 on PATH may not.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python with numpy/matplotlib")

# Every outside dependency, each naming its Debian package when missing.
include(cmake/OmniDependencies.cmake)

add_compile_options(-Wall -Wextra -Wpedantic)
# No fused multiply-add contraction anywhere: GCC contracts a*b+c by default even in C++17
# mode whenever the target has FMA (the AVX-512 clone of the RBF layer does), which would
# make results depend on the CPU. With it off, every CPU gives the same bits.
add_compile_options(-ffp-contract=off)
include(cmake/Sanitizers.cmake)
include(cmake/OmniStartup.cmake)
include(cmake/OmniNpm.cmake)

# --- Layer 1: algorithms (pure C++17 + Eigen; no DDS, no YAML, no threads) ---
add_library(omni_algo ${OMNI_LIBRARY_TYPE}
  sim/src/robot_model.cpp
  sim/src/plant.cpp
  sim/src/teleop.cpp
  sim/src/steppers.cpp
  components/trajectory/src/trajectory.cpp
  components/observer/src/observer.cpp
  components/controller/src/controller.cpp
)
target_include_directories(omni_algo PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/sim/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/components/trajectory/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/components/observer/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/components/controller/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(omni_algo PUBLIC Eigen3::Eigen)
# Code that calls the algorithms (a user's component too) computes with the same bits.
target_compile_options(omni_algo INTERFACE -ffp-contract=off)
# sqrt without the errno bookkeeping: the norms are never negative, and sqrt is correctly
# rounded either way (same bits); it lets the projection's sqrt stay one instruction.
target_compile_options(omni_algo PRIVATE -fno-math-errno)

# --- Layer 2: scenario and parameters (ROS 2 params YAML, validation ranges, scenario files,
# logs, checkpoints): YAML, no DDS ---
add_library(omni_scenario ${OMNI_LIBRARY_TYPE}
  components/scenario/src/params.cpp
  components/scenario/src/yaml_file.cpp
  components/scenario/src/scenario.cpp
  components/scenario/src/log_format.cpp
  components/scenario/src/checkpoint.cpp
  components/scenario/src/limits.cpp
  components/scenario/src/timing.cpp)
target_include_directories(omni_scenario PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/components/scenario/include>
                                                 $<INSTALL_INTERFACE:include>)
target_link_libraries(omni_scenario PUBLIC omni_algo yaml-cpp)

# --- Layer 4: the runtime's DDS-free pieces (input guard, deadline accounting); its
# headers that use the middleware (diagnostics) need omni_middleware, linked by their users ---
add_library(omni_runtime ${OMNI_LIBRARY_TYPE}
  components/runtime/src/input_guard.cpp
  components/runtime/src/deadline.cpp
  components/runtime/src/step_input.cpp)
# runtime/faults.hpp names the hardware interface's fault codes (a header of layer 2).
target_include_directories(omni_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/components/runtime/include>
                                                $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/components/bridges/include>
                                                $<INSTALL_INTERFACE:include>)
target_link_libraries(omni_runtime PUBLIC omni_scenario)

# --- Layer 6, without DDS: the direct runner, Table 1 reports, study fingerprints ---
add_library(omni_direct STATIC
  bringup/src/direct_runner.cpp
  bringup/src/report.cpp
  bringup/src/sha256.cpp
  bringup/src/scenario_fingerprint.cpp
  ${CMAKE_BINARY_DIR}/generated/omni_build_version.cpp
)
# The build's version (omni/bringup/build_version.hpp), from the sources' git commit: written
# on every build, rewritten only when it changes (omni study records it beside each run).
find_package(Git QUIET)
add_custom_target(omni_build_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_BINARY_DIR}/generated/omni_build_version.cpp
          -DPROJECT_VERSION=${PROJECT_VERSION} -DGIT_EXECUTABLE=${GIT_EXECUTABLE}
          -P ${PROJECT_SOURCE_DIR}/cmake/OmniBuildVersion.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/omni_build_version.cpp
  COMMENT "omni build version"
  VERBATIM)
add_dependencies(omni_direct omni_build_version)
target_include_directories(omni_direct PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/bringup/include)
target_link_libraries(omni_direct PUBLIC omni_scenario omni_runtime)

# --- Layer 2: middleware over Fast DDS ---
if(OMNI_WITH_DDS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/components/core/CMakeLists.txt)
  add_subdirectory(components/core)
  add_subdirectory(components)
endif()

# --- Layer 3/4: components, container, launcher, the omni CLI ---
add_subdirectory(bringup)

# --- Layer 7: the Python tools' native backend (pybind11 over the middleware) ---
if(OMNI_WITH_DDS AND OMNI_WITH_PYTHON)
  add_subdirectory(tools/native)
endif()

# cmake --install: the libraries, public headers, the omni executable and the CMake package
# (find_package(omni), omni_add_component) for components built outside this tree.
if(OMNI_WITH_DDS AND TARGET omni_runtime_graph)
  include(cmake/OmniInstall.cmake)
  # omni_add_component() in this tree too (the tests' component libraries).
  set(OMNI_VERSION ${PROJECT_VERSION})
  set(OMNI_COMPONENT_RUNTIME omni_runtime_graph)
  include(cmake/OmniComponent.cmake)
endif()

if(OMNI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
