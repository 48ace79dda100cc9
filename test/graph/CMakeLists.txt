# The DDS component graph: equivalence with the direct runner, monitors, launch files,
# signals, lifecycle. Real processes and participants on loopback; each test uses its own
# DDS domain so that ctest -j runs them side by side without cross-talk.
add_executable(graph_monitor graph_monitor.cpp)
target_link_libraries(graph_monitor PRIVATE omni_middleware)

add_executable(bad_sample_injector bad_sample_injector.cpp)
target_link_libraries(bad_sample_injector PRIVATE omni_middleware)

# A writer outside the middleware (raw Fast DDS) for the wire-trust tests (issue #28).
add_executable(raw_wire_writer raw_wire_writer.cpp)
target_link_libraries(raw_wire_writer PRIVATE omni_middleware fastrtps fastcdr)

add_executable(omni_graph_tests test_graph.cpp test_launch.cpp test_launch_output.cpp test_lifecycle.cpp test_bad_input.cpp test_teleop.cpp
  test_fleet.cpp test_scheduling.cpp test_wire_trust.cpp)
target_link_libraries(omni_graph_tests PRIVATE omni_components GTest::gtest_main)
target_compile_definitions(omni_graph_tests PRIVATE ${OMNI_TEST_DEFS}
  OMNI_LOOPBACK_PROFILE="${OMNI_FASTDDS_LOOPBACK_PROFILE}"
  OMNI_GRAPH_MONITOR="$<TARGET_FILE:graph_monitor>"
  OMNI_INJECTOR="$<TARGET_FILE:bad_sample_injector>"
  OMNI_RAW_WIRE_WRITER="$<TARGET_FILE:raw_wire_writer>")
add_dependencies(omni_graph_tests omni graph_monitor bad_sample_injector raw_wire_writer)
gtest_discover_tests(omni_graph_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS graph)

# The commanders' arbitration (runtime/origin.hpp), without DDS: no label, so CI's ASan stage
# runs it too.
add_executable(omni_commander_tests test_commander_table.cpp)
target_link_libraries(omni_commander_tests PRIVATE omni_runtime_graph GTest::gtest_main)
gtest_discover_tests(omni_commander_tests DISCOVERY_TIMEOUT 60)

# No byte sequence on the wire hangs a component (issue #28): a minute of malformed CDR on
# every control-path topic, in lockstep and in realtime; serial, as the realtime tests.
add_executable(omni_wire_fuzz_tests test_wire_fuzz.cpp)
target_link_libraries(omni_wire_fuzz_tests PRIVATE omni_direct GTest::gtest_main)
target_compile_definitions(omni_wire_fuzz_tests PRIVATE ${OMNI_TEST_DEFS}
  OMNI_LOOPBACK_PROFILE="${OMNI_FASTDDS_LOOPBACK_PROFILE}"
  OMNI_RAW_WIRE_WRITER="$<TARGET_FILE:raw_wire_writer>")
add_dependencies(omni_wire_fuzz_tests omni raw_wire_writer)
# Labelled graph: DDS graphs, which CI runs uninstrumented only (.ci/run leaves graph out of
# its ASan stage). (gtest_discover_tests's PROPERTIES cannot carry a list of labels.)
gtest_discover_tests(omni_wire_fuzz_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE LABELS graph)

# Realtime runs measure wall-clock behaviour: they run alone (RUN_SERIAL), so that other
# tests starting processes on the two cores do not starve them.
add_executable(omni_realtime_tests test_realtime.cpp test_wire_trust_realtime.cpp test_commanders.cpp)
target_link_libraries(omni_realtime_tests PRIVATE omni_direct omni_middleware GTest::gtest_main)
target_compile_definitions(omni_realtime_tests PRIVATE ${OMNI_TEST_DEFS}
  OMNI_LOOPBACK_PROFILE="${OMNI_FASTDDS_LOOPBACK_PROFILE}"
  OMNI_RAW_WIRE_WRITER="$<TARGET_FILE:raw_wire_writer>")
add_dependencies(omni_realtime_tests omni raw_wire_writer)
gtest_discover_tests(omni_realtime_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE LABELS realtime)

# ROS 2 parameter and lifecycle services (issue #27): a client on raw Fast DDS (not the
# middleware) against a running container.
add_executable(omni_services_tests test_node_services.cpp)
target_link_libraries(omni_services_tests PRIVATE omni_middleware fastrtps fastcdr GTest::gtest_main)
target_compile_definitions(omni_services_tests PRIVATE ${OMNI_TEST_DEFS}
  OMNI_LOOPBACK_PROFILE="${OMNI_FASTDDS_LOOPBACK_PROFILE}")
add_dependencies(omni_services_tests omni)
gtest_discover_tests(omni_services_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS graph)
