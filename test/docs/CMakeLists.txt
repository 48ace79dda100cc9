# The README's own commands (issue 20): every command of its "Quick start" and "Using it"
# blocks, as written, in a fresh temporary folder, against this build. Fixed DDS domain 56.
add_test(NAME docs.readme_commands
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(docs.readme_commands PROPERTIES LABELS "graph;docs" TIMEOUT 300)
