# Several hosts (issue #10): the paper scenario over three network namespaces joined by veth
# pairs, discovering through two Fast DDS Discovery Servers (`fastdds discovery`). Needs root
# for `ip netns` (skips, saying so, without it); makes and removes its namespaces itself.
if(NOT TARGET omni_components)
  return()
endif()
add_executable(omni_hosts_tests test_hosts.cpp)
target_link_libraries(omni_hosts_tests PRIVATE GTest::gtest_main)
target_compile_definitions(omni_hosts_tests PRIVATE ${OMNI_TEST_DEFS})
add_dependencies(omni_hosts_tests omni)
gtest_discover_tests(omni_hosts_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 90 LABELS hosts)
