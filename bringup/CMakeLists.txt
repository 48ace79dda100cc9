# The omni command line. Sub-commands register themselves (cmd_*.cpp); the DDS ones are
# added when the middleware is built.
set(OMNI_CLI_SOURCES
  src/omni_main.cpp
  src/cli.cpp
  src/cmd_simulate.cpp
  src/cmd_report.cpp
  src/cmd_study.cpp
  src/study.cpp
)
list(APPEND OMNI_CLI_SOURCES src/mcap.cpp src/cmd_bag.cpp)
if(TARGET omni_components)
  list(APPEND OMNI_CLI_SOURCES src/cmd_container.cpp src/cmd_launch.cpp src/launch_file.cpp src/launch_check.cpp
    src/launch_process.cpp src/launch_recorder.cpp src/launch_supervisor.cpp)
  # DDS Security keystores and enclaves (SROS2 layout) with openssl.
  list(APPEND OMNI_CLI_SOURCES src/cmd_security.cpp)
  # The Robotino emulator (components/bridges): HTTP on 127.0.0.1 backed by the wheel-speed plant.
  list(APPEND OMNI_CLI_SOURCES src/cmd_robotino_emulator.cpp)
  # Foxglove: the foxglove_bridge component alone in a process (components/foxglove).
  list(APPEND OMNI_CLI_SOURCES src/cmd_foxglove_bridge.cpp)
  # Recordings (MCAP): record/replay/bag, with the schemas of the middleware
  # (omni/core/interfaces.hpp: the IDL and .msg texts generated from idl/).
  list(APPEND OMNI_CLI_SOURCES src/cmd_record.cpp src/cmd_replay.cpp src/bag_writer.cpp src/mcap_ros.cpp)
endif()
add_library(omni_cli_commands OBJECT ${OMNI_CLI_SOURCES})
# omni study draws its plots with tools/study_plots.py of this source tree.
set_property(SOURCE src/cmd_study.cpp APPEND PROPERTY COMPILE_DEFINITIONS OMNI_SOURCE_DIR_FOR_TOOLS="${PROJECT_SOURCE_DIR}")
target_link_libraries(omni_cli_commands PUBLIC omni_direct PkgConfig::OMNI_ZSTD PkgConfig::OMNI_LZ4 PRIVATE CLI11::CLI11)
if(TARGET omni_components)
  target_link_libraries(omni_cli_commands PUBLIC omni_components)
  # cmd_report reads recordings (.mcap) only when the wire types are built.
  target_compile_definitions(omni_cli_commands PRIVATE OMNI_WITH_RECORDINGS=1)
endif()
target_include_directories(omni_cli_commands PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
# `omni report --out` draws the figures with this script (matplotlib, system python).
get_filename_component(_omni_plot_script "${CMAKE_CURRENT_SOURCE_DIR}/../tools/omni_report_plots.py" ABSOLUTE)
set(OMNI_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python with matplotlib for omni report --out")
target_compile_definitions(omni_cli_commands PRIVATE OMNI_REPORT_PLOTS="${_omni_plot_script}"
                           OMNI_PYTHON="${OMNI_PYTHON}")
add_executable(omni $<TARGET_OBJECTS:omni_cli_commands>)
target_link_libraries(omni PRIVATE omni_cli_commands)
omni_startup_link_order(omni)
if(TARGET omni_components)
  # Object libraries' objects reach only targets that link them directly.
  target_link_libraries(omni PRIVATE omni_components)
endif()
