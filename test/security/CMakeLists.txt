# DDS Security (issue #9): keystores made by `omni security`, secured graphs, participants
# without identity or permission, a capture of the loopback traffic, bad certificates.
# Keystores are generated in each test's temporary folder at test time (never committed).
if(NOT TARGET omni_components)
  return()
endif()
add_executable(security_probe security_probe.cpp)
target_link_libraries(security_probe PRIVATE omni_middleware)

add_executable(omni_security_tests test_security.cpp)
target_link_libraries(omni_security_tests PRIVATE GTest::gtest_main Threads::Threads)
target_compile_definitions(omni_security_tests PRIVATE ${OMNI_TEST_DEFS}
  OMNI_LOOPBACK_PROFILE="${OMNI_FASTDDS_LOOPBACK_PROFILE}"
  OMNI_UDP_LOOPBACK_PROFILE="${OMNI_FASTDDS_UDP_LOOPBACK_PROFILE}"
  OMNI_SECURITY_PROBE="$<TARGET_FILE:security_probe>")
add_dependencies(omni_security_tests omni security_probe)
gtest_discover_tests(omni_security_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 90 LABELS security)
