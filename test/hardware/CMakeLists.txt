# The hardware boundary: the Robotino REST bridge against the emulator (real HTTP on
# 127.0.0.1), conversions and limits (omni_hardware_unit_tests), and the whole graph
# against the emulator in separate processes (omni_hardware_graph_tests). Label: hardware.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OMNI_TEST_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_executable(omni_hardware_unit_tests test_hardware_unit.cpp)
add_dependencies(omni_hardware_unit_tests omni_robotino_http)  # loaded at run time
target_link_libraries(omni_hardware_unit_tests PRIVATE omni_bridges omni_direct PkgConfig::OMNI_TEST_HTTPLIB GTest::gtest_main)
add_dependencies(omni_hardware_unit_tests omni)
target_compile_definitions(omni_hardware_unit_tests PRIVATE ${OMNI_TEST_DEFS})
gtest_discover_tests(omni_hardware_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60 LABELS hardware)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_hardware_graph.cpp)
  add_executable(omni_hardware_graph_tests test_hardware_graph.cpp)
  target_link_libraries(omni_hardware_graph_tests PRIVATE omni_components omni_direct PkgConfig::OMNI_TEST_HTTPLIB GTest::gtest_main)
  target_compile_definitions(omni_hardware_graph_tests PRIVATE ${OMNI_TEST_DEFS}
    OMNI_LOOPBACK_PROFILE="${OMNI_FASTDDS_LOOPBACK_PROFILE}"
    OMNI_RAW_WIRE_WRITER="$<TARGET_FILE:raw_wire_writer>")
  add_dependencies(omni_hardware_graph_tests omni raw_wire_writer)
  # The circle's accuracy is wall-clock behaviour: it runs alone (RUN_SERIAL, as the realtime
  # tests), since other tests' processes on the two cores starve the emulator and the graph.
  gtest_discover_tests(omni_hardware_graph_tests TEST_FILTER "-HardwareGraph.PaperCircle*"
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS hardware)
  gtest_discover_tests(omni_hardware_graph_tests TEST_FILTER "HardwareGraph.PaperCircle*"
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE LABELS hardware)
endif()

# Delay-aware control (issue #24): the intelligent controller (its robust variant) with
# delay_compensation: predict over a 40 ms / 10 ms / 2 % link, stalled once past the bridge's
# command watchdog, against the paper's law without latency and computed torque over the
# link, at time scale 2 (about 100 s; wall-clock behaviour, so it runs alone). By hand:
#   /usr/bin/python3 test/hardware/test_delay_compensation.py build/bin/omni out/delay_compensation
add_test(NAME hardware.delay_compensation
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_delay_compensation.py
          ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/omni ${CMAKE_CURRENT_BINARY_DIR}/delay_compensation)
set_tests_properties(hardware.delay_compensation PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS hardware
  PASS_REGULAR_EXPRESSION "DELAY COMPENSATION OK"
  ENVIRONMENT "OMNI_FASTDDS_PROFILE=${OMNI_FASTDDS_LOOPBACK_PROFILE}")
