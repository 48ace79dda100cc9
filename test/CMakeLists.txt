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
  unit/test_scenario_fingerprint.cpp
  unit/test_checkpoint.cpp
  unit/test_teleop.cpp
  unit/test_runtime.cpp
)
target_link_libraries(omni_unit_tests PRIVATE omni_direct GTest::gtest_main)
target_compile_definitions(omni_unit_tests PRIVATE ${OMNI_TEST_DEFS})
gtest_discover_tests(omni_unit_tests DISCOVERY_TIMEOUT 60)

# Whole-scenario tests through the direct runner and the omni executable.
add_executable(omni_scenario_tests
  integration/test_paper_scenario.cpp
  integration/test_cli.cpp
  integration/test_cli_conventions.cpp
  integration/test_study_scenarios.cpp
  integration/test_study_cli.cpp
)
target_link_libraries(omni_scenario_tests PRIVATE omni_direct GTest::gtest_main)
target_compile_definitions(omni_scenario_tests PRIVATE ${OMNI_TEST_DEFS})
add_dependencies(omni_scenario_tests omni)
gtest_discover_tests(omni_scenario_tests DISCOVERY_TIMEOUT 60)
# docs/study.md's tables against this build (tools/study_tables.py).
add_subdirectory(study)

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
if(TARGET omni_components AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/CMakeLists.txt)
  add_subdirectory(foxglove)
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
add_subdirectory(setup)
add_subdirectory(docs)
if(TARGET omni_runtime_graph)
  add_subdirectory(components)
endif()
if(TARGET omni_native)
  add_subdirectory(tools)
endif()
add_subdirectory(security)
add_subdirectory(hosts)

# Nothing on the control path allocates after activation (global operator new counted).
add_executable(omni_alloc_tests alloc/test_no_allocation.cpp)
target_link_libraries(omni_alloc_tests PRIVATE omni_direct GTest::gtest_main)
target_compile_definitions(omni_alloc_tests PRIVATE ${OMNI_TEST_DEFS})
gtest_discover_tests(omni_alloc_tests DISCOVERY_TIMEOUT 60)

# Nothing on the control path allocates per message hop after activation: two processes
# (and one, intra-process) each counting every malloc/operator new with its backtrace.
if(TARGET omni_middleware)
  add_executable(alloc_hop_peer alloc/alloc_hop_peer.cpp alloc/alloc_trace.cpp)
  target_link_libraries(alloc_hop_peer PRIVATE omni_middleware ${CMAKE_DL_LIBS})
  # -rdynamic: the backtraces name our own (statically linked) middleware functions too.
  set_target_properties(alloc_hop_peer PROPERTIES ENABLE_EXPORTS ON)
  add_executable(omni_alloc_hop_tests alloc/test_hop_allocation.cpp)
  target_link_libraries(omni_alloc_hop_tests PRIVATE GTest::gtest_main)
  target_compile_definitions(omni_alloc_hop_tests PRIVATE ${OMNI_TEST_DEFS}
    OMNI_ALLOC_HOP_PEER="$<TARGET_FILE:alloc_hop_peer>")
  add_dependencies(omni_alloc_hop_tests alloc_hop_peer)
  # One CTest per case (plain add_test: gtest_discover_tests cannot pass a list of labels).
  add_test(NAME alloc.hop.intra_process
    COMMAND omni_alloc_hop_tests --gtest_filter=HopAllocation.IntraProcessHopAllocatesNothing)
  add_test(NAME alloc.hop.counter COMMAND omni_alloc_hop_tests --gtest_filter=HopAllocation.CounterSeesEveryAllocatorAndThread)
  add_test(NAME alloc.hop.inter_process_control_qos
    COMMAND omni_alloc_hop_tests --gtest_filter=HopAllocation/InterProcess.*/0)
  add_test(NAME alloc.hop.inter_process_realtime_qos
    COMMAND omni_alloc_hop_tests --gtest_filter=HopAllocation/InterProcess.*/1)
  add_test(NAME alloc.hop.inter_process_best_effort_qos
    COMMAND omni_alloc_hop_tests --gtest_filter=HopAllocation/InterProcess.*/2)
  set_tests_properties(alloc.hop.counter alloc.hop.intra_process alloc.hop.inter_process_control_qos
    alloc.hop.inter_process_realtime_qos alloc.hop.inter_process_best_effort_qos
    PROPERTIES TIMEOUT 60 LABELS "alloc;middleware")
endif()

# Layers only point down (docs/design.md): the include lines of every source file.
add_test(NAME layers.include_lines COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME layers.self_test COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.py --self-test)
