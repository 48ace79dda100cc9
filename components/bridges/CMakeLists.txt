# Hardware bridges: the hardware interface (read/write, as ros2_control), the Robotino REST
# bridge and the Robotino emulator (HTTP with cpp-httplib, JSON with nlohmann-json).
# No DDS here: the bridge component (src/hardware_component.cpp) is compiled into
# omni_components (components/CMakeLists.txt).
#
# The HTTP code (the bridge's client, the emulator's server) is a module of its own,
# libomni_robotino_http.so, loaded by the first RobotinoRest or RobotinoEmulator
# (src/http_backend.hpp): no omni process links cpp-httplib.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OMNI_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json 3 REQUIRED)
add_library(omni_bridges STATIC
  src/robotino_kinematics.cpp
  src/move_to_start.cpp
  src/robotino_parse.cpp
  src/http_module.cpp)
target_include_directories(omni_bridges PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(omni_bridges PUBLIC omni_algo ${CMAKE_DL_LIBS} PRIVATE nlohmann_json::nlohmann_json
                      Threads::Threads)

add_library(omni_robotino_http MODULE
  src/robotino_rest.cpp
  src/robotino_emulator.cpp
  src/http_module_entry.cpp)
target_link_libraries(omni_robotino_http PRIVATE omni_bridges PkgConfig::OMNI_HTTPLIB nlohmann_json::nlohmann_json
                      Threads::Threads)
# Only the entry point is exported; the static libraries' code inside stays private.
set_target_properties(omni_robotino_http PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
target_link_options(omni_robotino_http PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
