# Middleware (layer 2) tests: real DomainParticipants, real child processes,
# all traffic on loopback via config/fastdds_loopback.xml. Each test process
# uses its own DDS domain and topic names (see mw_test_util.hpp).
find_package(GTest REQUIRED)
include(GoogleTest)

if(NOT TARGET omni_middleware)
  message(FATAL_ERROR "test/middleware needs the omni_middleware target (components/core, OMNI_WITH_DDS=ON)")
endif()

add_library(omni_mw_test_support INTERFACE)
target_include_directories(omni_mw_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(omni_mw_test_support INTERFACE omni_middleware)
target_compile_definitions(omni_mw_test_support INTERFACE
  OMNI_TEST_FASTDDS_PROFILE="${OMNI_FASTDDS_LOOPBACK_PROFILE}")

# The child process of the multi-process tests.
add_executable(mw_peer mw_peer.cpp)
target_link_libraries(mw_peer PRIVATE omni_mw_test_support)
# Two participants of one process under a liveliness storm (two_participants_test.cpp).
add_executable(liveliness_stress liveliness_stress.cpp)
target_link_libraries(liveliness_stress PRIVATE omni_mw_test_support fastrtps fastcdr)

add_executable(middleware_test
  topic_names_test.cpp
  remote_pubsub_test.cpp
  intra_process_test.cpp
  multiprocess_test.cpp
  zero_copy_test.cpp
  qos_events_test.cpp
  writers_on_demand_test.cpp
  ros_graph_test.cpp
  launch_barrier_test.cpp
  two_participants_test.cpp)
target_link_libraries(middleware_test PRIVATE omni_mw_test_support GTest::gtest_main)
target_compile_definitions(middleware_test PRIVATE OMNI_TEST_MW_PEER="$<TARGET_FILE:mw_peer>"
  OMNI_TEST_LIVELINESS_STRESS="$<TARGET_FILE:liveliness_stress>")
add_dependencies(middleware_test mw_peer liveliness_stress)

# One CTest per TEST(): every test gets a fresh process (fresh participants,
# its own domain), and a hang shows up as one test's timeout.
gtest_discover_tests(middleware_test
  TEST_PREFIX "middleware."
  PROPERTIES TIMEOUT 30 LABELS middleware
  DISCOVERY_TIMEOUT 30)

# The tests that cross processes or participants again under the other two
# Fast DDS profiles: data sharing (zero copy through shared memory) and UDP
# only. The loan path must be taken, and every sample arrive, in all three.
# MultiProcess.* wait for acknowledgments across processes, which Fast DDS
# 2.9.1 does not always deliver from data-sharing readers (docs/design.md, "Zero copy
# and intra-process delivery"): not run with data sharing; the ZeroCopy tests cover delivery.
set(_cross "ZeroCopy.*:LoanedWire/*:RemotePubSub/*:IntraProcess.LocalAndOtherProcess*:IntraProcess.LateRemote*")
gtest_discover_tests(middleware_test
  TEST_PREFIX "middleware.datasharing."
  TEST_FILTER "${_cross}"
  PROPERTIES TIMEOUT 30 LABELS middleware ENVIRONMENT "OMNI_FASTDDS_PROFILE=${OMNI_FASTDDS_DATASHARING_PROFILE}"
  DISCOVERY_TIMEOUT 30)
gtest_discover_tests(middleware_test
  TEST_PREFIX "middleware.udp."
  TEST_FILTER "${_cross}:MultiProcess.*"
  PROPERTIES TIMEOUT 30 LABELS middleware ENVIRONMENT "OMNI_FASTDDS_PROFILE=${OMNI_FASTDDS_UDP_LOOPBACK_PROFILE}"
  DISCOVERY_TIMEOUT 30)

# And with DDS writers on demand (ContextOptions::writers_on_demand, OMNI_DDS_WRITERS):
# every sample must arrive although the writers appear only with the remote readers.
# And with every sample from another process run by the executor's thread
# (OMNI_DISPATCH=executor; the default runs it on Fast DDS's receive thread).
gtest_discover_tests(middleware_test
  TEST_PREFIX "middleware.executor."
  TEST_FILTER "${_cross}:MultiProcess.*:QosEvents.*"
  PROPERTIES TIMEOUT 30 LABELS middleware ENVIRONMENT "OMNI_DISPATCH=executor"
  DISCOVERY_TIMEOUT 30)

gtest_discover_tests(middleware_test
  TEST_PREFIX "middleware.on_demand."
  TEST_FILTER "${_cross}:MultiProcess.*:QosEvents.*"
  PROPERTIES TIMEOUT 30 LABELS middleware ENVIRONMENT "OMNI_DDS_WRITERS=on_demand"
  DISCOVERY_TIMEOUT 30)

add_test(NAME middleware.public_headers_have_no_fastdds
  COMMAND ${CMAKE_COMMAND}
    -DINCLUDE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/../../components/core/include
    -DGENERATED_DIR=$<TARGET_PROPERTY:omni_msgs_cpp,OMNI_GENERATED_DIR>
    -DTU_HEADER=omni/core/transport.hpp
    -DCXX=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_public_headers.cmake)
set_tests_properties(middleware.public_headers_have_no_fastdds PROPERTIES LABELS middleware)
