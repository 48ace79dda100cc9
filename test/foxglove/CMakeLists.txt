# The Foxglove bridge (components/foxglove), checked with Foxglove's own client and parsers:
# @foxglove/ws-protocol (FoxgloveClient over the `ws` WebSocket), @foxglove/rosmsg and
# @foxglove/rosmsg2-serialization, run by node. The packages are installed at configure time
# into the build tree (cmake/OmniNpm.cmake), as test/recording does; if that fails the tests still run
# and fail, saying why - they are never skipped.
if(OMNI_WITH_NODE)
omni_npm_install(_npm_prefix "foxglove.*")

# Each mode on a DDS domain of its own (50-54); cli_errors and launch share 54 and never run
# at the same time.
set(_modes lockstep slow_client bad_input clients_realtime launch cli_errors)
set(_domains 50 51 52 53 54 54)
foreach(_mode _domain IN ZIP_LISTS _modes _domains)
  add_test(NAME foxglove.${_mode}
           COMMAND "${OMNI_NODE_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/check_foxglove.js" ${_mode}
                   --omni "$<TARGET_FILE:omni>" --source "${PROJECT_SOURCE_DIR}"
                   --work "${CMAKE_CURRENT_BINARY_DIR}/work")
  set_tests_properties(foxglove.${_mode} PROPERTIES
    LABELS foxglove
    TIMEOUT 180
    ENVIRONMENT "NODE_PATH=${_npm_prefix}/node_modules;OMNI_FASTDDS_PROFILE=${OMNI_FASTDDS_LOOPBACK_PROFILE};ROS_DOMAIN_ID=${_domain}")
endforeach()
# They start DDS graphs (and one runs on the wall clock): one at a time, like the recording tests.
set_tests_properties(foxglove.lockstep foxglove.slow_client foxglove.bad_input foxglove.clients_realtime
                     foxglove.launch foxglove.cli_errors PROPERTIES RESOURCE_LOCK omni_dds_graph)
# clients_realtime counts wall-clock deadline misses: it runs alone (RUN_SERIAL), as the
# realtime graph tests do (test/graph), so that another test on the two cores cannot cause them.
set_tests_properties(foxglove.clients_realtime PROPERTIES RUN_SERIAL TRUE)
endif()
