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
if(TARGET omni_components)
  list(APPEND OMNI_CLI_SOURCES src/cmd_container.cpp src/cmd_launch.cpp src/launch.cpp)
endif()
add_library(omni_cli_commands OBJECT ${OMNI_CLI_SOURCES})
# omni study draws its plots with tools/study_plots.py of this source tree.
set_property(SOURCE src/cmd_study.cpp APPEND PROPERTY COMPILE_DEFINITIONS OMNI_SOURCE_DIR_FOR_TOOLS="${PROJECT_SOURCE_DIR}")
target_link_libraries(omni_cli_commands PUBLIC omni_params)
if(TARGET omni_components)
  target_link_libraries(omni_cli_commands PUBLIC omni_components)
endif()
add_executable(omni $<TARGET_OBJECTS:omni_cli_commands>)
target_link_libraries(omni PRIVATE omni_cli_commands)
if(TARGET omni_components)
  # Object libraries' objects reach only targets that link them directly.
  target_link_libraries(omni PRIVATE omni_components)
endif()
