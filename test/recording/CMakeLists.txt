# Recordings (MCAP) and reports, checked with the ecosystem's readers: Foxglove's
# @mcap/core (with @foxglove/wasm-zstd and @foxglove/wasm-lz4), @foxglove/rosmsg,
# @foxglove/ros2idl-parser and @foxglove/rosmsg2-serialization, and `yaml` (npm), run by
# node. The packages are installed at configure time into the build tree (gitignored);
# if that fails the tests still run and fail, saying why - they are never skipped.
# node and npm: cmake/OmniDependencies.cmake (these tests need OMNI_WITH_NODE).
if(OMNI_WITH_NODE)
set(OMNI_NODE "${OMNI_NODE_EXECUTABLE}")
omni_npm_install(_npm_prefix "recording.*")

set(_node "${OMNI_NODE}")
# Each mode on a DDS domain of its own (40-49), so that nothing else on the machine mixes in.
set(_domain 40)
set(_modes launch_record ros_topics report_reference sigterm replay replay_options compression split cli_errors
           realtime_record)
foreach(_mode IN LISTS _modes)
  add_test(NAME recording.${_mode}
           COMMAND "${_node}" "${CMAKE_CURRENT_SOURCE_DIR}/check_recording.js" ${_mode}
                   --omni "$<TARGET_FILE:omni>" --source "${PROJECT_SOURCE_DIR}"
                   --work "${CMAKE_CURRENT_BINARY_DIR}/work")
  set_tests_properties(recording.${_mode} PROPERTIES
    LABELS recording
    TIMEOUT 180
    ENVIRONMENT "NODE_PATH=${_npm_prefix}/node_modules;OMNI_FASTDDS_PROFILE=${OMNI_FASTDDS_LOOPBACK_PROFILE};ROS_DOMAIN_ID=${_domain}")
  math(EXPR _domain "${_domain} + 1")
endforeach()
# Each test starts DDS graphs; run them one at a time so discovery and timing do not
# compete with each other on a 2-core machine.
set_tests_properties(recording.launch_record recording.realtime_record recording.ros_topics recording.sigterm recording.replay
                     recording.replay_options recording.compression recording.split
                     PROPERTIES RESOURCE_LOCK omni_dds_graph)
endif()

# MCAP writer/reader unit tests (format details no external reader checks for us).
add_executable(omni_mcap_tests test_mcap.cpp "${PROJECT_SOURCE_DIR}/bringup/src/mcap.cpp")
target_include_directories(omni_mcap_tests PRIVATE "${PROJECT_SOURCE_DIR}/bringup/include")
target_link_libraries(omni_mcap_tests PRIVATE GTest::gtest_main PkgConfig::OMNI_ZSTD PkgConfig::OMNI_LZ4)
gtest_discover_tests(omni_mcap_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS recording)

# Raw (CDR) endpoints of the middleware: typed <-> raw across two participants.
add_executable(omni_raw_transport_tests test_raw_transport.cpp)
target_link_libraries(omni_raw_transport_tests PRIVATE omni_middleware GTest::gtest_main)
gtest_discover_tests(omni_raw_transport_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS recording ENVIRONMENT "OMNI_FASTDDS_PROFILE=${OMNI_FASTDDS_LOOPBACK_PROFILE}")
