find_package(benchmark REQUIRED)
add_executable(omni_bench_algorithms bench_algorithms.cpp)
target_link_libraries(omni_bench_algorithms PRIVATE omni_direct benchmark::benchmark)
target_compile_definitions(omni_bench_algorithms PRIVATE OMNI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One-way hop latency (ours next to raw Fast DDS, in a container and between
# processes under the three loopback profiles) and the paper scenario's wall time.
if(TARGET omni_middleware AND TARGET omni)
  add_executable(omni_bench_latency bench_latency.cpp)
  target_include_directories(omni_bench_latency PRIVATE ${PROJECT_SOURCE_DIR}/test/middleware)
  target_link_libraries(omni_bench_latency PRIVATE omni_middleware fastrtps fastcdr)
  target_compile_definitions(omni_bench_latency PRIVATE OMNI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    OMNI_CLI="$<TARGET_FILE:omni>")
  add_dependencies(omni_bench_latency omni)
endif()

# Round trip of get_parameters and set_parameters (a controller's node services in another
# process) next to a plain topic round trip, in one run (docs/ros2-services.md).
if(TARGET omni_middleware AND TARGET omni)
  add_executable(omni_bench_services bench_services.cpp)
  target_link_libraries(omni_bench_services PRIVATE omni_middleware)
  target_compile_definitions(omni_bench_services PRIVATE OMNI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    OMNI_CLI="$<TARGET_FILE:omni>")
  add_dependencies(omni_bench_services omni)
endif()

# The machine's floor under realtime deadline misses: a SCHED_FIFO thread per CPU that only
# wakes up every period (tools/omni_bench.py prints it beside the 1 kHz rows).
add_executable(omni_bench_timer_floor bench_timer_floor.cpp)
find_package(Threads REQUIRED)
target_link_libraries(omni_bench_timer_floor PRIVATE Threads::Threads)

# Raw Fast DDS discovery between processes started together (no project code on the path):
# the floor under a graph's start-up across processes.
if(TARGET omni_msgs_cpp)
  add_executable(omni_bench_discovery bench_discovery.cpp)
  target_link_libraries(omni_bench_discovery PRIVATE omni_msgs_cpp fastrtps fastcdr)
  target_compile_definitions(omni_bench_discovery PRIVATE OMNI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# omni record on a 100-robot realtime fleet per chunk compression mode (msg/s with zero
# drops, CPU %, bytes per message), side by side in one run. A benchmark of many minutes, not
# a test: run it by hand (docs/recording.md),
#   /usr/bin/python3 test/bench/bench_record.py --omni build/bin/omni --out out/bench_record
