find_package(benchmark REQUIRED)
add_executable(omni_bench_algorithms bench_algorithms.cpp)
target_link_libraries(omni_bench_algorithms PRIVATE omni_params benchmark::benchmark)
target_compile_definitions(omni_bench_algorithms PRIVATE OMNI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
