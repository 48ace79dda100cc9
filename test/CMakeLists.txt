find_package(GTest REQUIRED)
include(GoogleTest)

set(OMNI_TEST_DEFS
  OMNI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  OMNI_BINARY_DIR="${PROJECT_BINARY_DIR}"
  OMNI_BIN="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/omni"
  OMNI_REFERENCE_DIR="${PROJECT_SOURCE_DIR}/../shared/reference-data")

# Unit tests of the algorithm layer and the parameter/scenario/log/report code.
add_executable(omni_unit_tests
  unit/test_robot_model.cpp
  unit/test_plant.cpp
  unit/test_trajectory.cpp
  unit/test_observer.cpp
  unit/test_controller.cpp
  unit/test_params.cpp
  unit/test_report.cpp
  unit/test_timing.cpp
  unit/test_study_algorithms.cpp
  unit/test_checkpoint.cpp
  unit/test_teleop.cpp
)
target_link_libraries(omni_unit_tests PRIVATE omni_params GTest::gtest_main)
target_compile_definitions(omni_unit_tests PRIVATE ${OMNI_TEST_DEFS})
gtest_discover_tests(omni_unit_tests DISCOVERY_TIMEOUT 60)

# Whole-scenario tests through the direct runner and the omni executable.
add_executable(omni_scenario_tests
  integration/test_paper_scenario.cpp
  integration/test_cli.cpp
  integration/test_study_scenarios.cpp
  integration/test_study_cli.cpp
)
target_link_libraries(omni_scenario_tests PRIVATE omni_params GTest::gtest_main)
target_compile_definitions(omni_scenario_tests PRIVATE ${OMNI_TEST_DEFS})
add_dependencies(omni_scenario_tests omni)
gtest_discover_tests(omni_scenario_tests DISCOVERY_TIMEOUT 60)

if(OMNI_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(TARGET omni_middleware AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/middleware/CMakeLists.txt)
  add_subdirectory(middleware)
endif()
if(TARGET omni_components AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/graph/CMakeLists.txt)
  add_subdirectory(graph)
endif()
if(TARGET omni_components AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/recording/CMakeLists.txt)
  add_subdirectory(recording)
endif()
add_subdirectory(ros2)
if(TARGET omni_components AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/interop/CMakeLists.txt)
  add_subdirectory(interop)
endif()
if(TARGET omni_bridges AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hardware/CMakeLists.txt)
  add_subdirectory(hardware)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
add_subdirectory(security)
add_subdirectory(hosts)

# Nothing on the control path allocates after activation (global operator new counted).
add_executable(omni_alloc_tests alloc/test_no_allocation.cpp)
target_link_libraries(omni_alloc_tests PRIVATE omni_params GTest::gtest_main)
target_compile_definitions(omni_alloc_tests PRIVATE ${OMNI_TEST_DEFS})
gtest_discover_tests(omni_alloc_tests DISCOVERY_TIMEOUT 60)
