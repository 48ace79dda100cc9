# Hardware bridges: the hardware interface (read/write, as ros2_control), the Robotino REST
# bridge and the Robotino emulator (HTTP with cpp-httplib, JSON with nlohmann-json).
# No DDS here: the bridge component (src/hardware_component.cpp) is compiled into
# omni_components (components/CMakeLists.txt).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OMNI_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json 3 REQUIRED)
add_library(omni_bridges STATIC
  src/robotino_kinematics.cpp
  src/move_to_start.cpp
  src/robotino_rest.cpp
  src/robotino_emulator.cpp)
target_include_directories(omni_bridges PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(omni_bridges PUBLIC omni_algo PRIVATE PkgConfig::OMNI_HTTPLIB nlohmann_json::nlohmann_json
                      Threads::Threads)
