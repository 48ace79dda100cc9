# Component libraries (docs/components.md): the tree installed into a temporary prefix,
# examples/pid_component built against it and run in the paper's graph, and the loader's
# refusals (test_components.py). The libraries below are the test's own: a second library
# for the same container (test_sink), one without the stamp, one of another version and one
# that registers a taken name.
omni_add_component(test_sink SOURCES sink_plugin.cpp NO_INSTALL)
omni_add_component(test_duplicate SOURCES duplicate_plugin.cpp COMPONENTS controller NO_INSTALL)
# Stamped by hand (another version), and not stamped at all: plain shared libraries.
add_library(test_stale SHARED stale_plugin.cpp)
add_library(test_nostamp SHARED sink_plugin.cpp)
foreach(_t test_sink test_duplicate test_stale test_nostamp)
  target_link_libraries(${_t} PRIVATE omni_runtime_graph)
  set_target_properties(${_t} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
add_test(NAME components.out_of_tree
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_components.py ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR} ${OMNI_READELF_EXECUTABLE})
set_tests_properties(components.out_of_tree PROPERTIES TIMEOUT 900 LABELS components)
