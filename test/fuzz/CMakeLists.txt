# Fuzz-style robustness of the configuration readers (parameter, scenario and launch files):
# deterministic seeded mutations of the project's real files, in-process and through omni.
add_executable(omni_fuzz_tests test_fuzz_config.cpp test_broken_corpus.cpp)
target_link_libraries(omni_fuzz_tests PRIVATE omni_direct GTest::gtest_main Threads::Threads)
target_compile_definitions(omni_fuzz_tests PRIVATE ${OMNI_TEST_DEFS})
if(TARGET omni_components)
  # load_launch/check_launch live in the CLI's sources; the registry needs the components.
  target_sources(omni_fuzz_tests PRIVATE ${PROJECT_SOURCE_DIR}/bringup/src/launch_file.cpp
                                         ${PROJECT_SOURCE_DIR}/bringup/src/launch_check.cpp)
  target_link_libraries(omni_fuzz_tests PRIVATE omni_components)
  target_compile_definitions(omni_fuzz_tests PRIVATE OMNI_FUZZ_LAUNCH=1)
endif()
add_dependencies(omni_fuzz_tests omni)
gtest_discover_tests(omni_fuzz_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS fuzz)
