# rave_bench: Google Benchmark harness. The benchmarks are registered at run time (one per plugin,
# per pipeline x scenario x detections per scan, and the thread throughput); see
# docs/benchmarking.md for the command and the committed results (bench/results/<machine>.json).
add_executable(rave_bench bench_main.cpp bench_data.cpp plugin_bench.cpp pipeline_bench.cpp
                          throughput_bench.cpp rig_bench.cpp)
target_link_libraries(rave_bench PRIVATE rave::core benchmark::benchmark)
target_compile_features(rave_bench PRIVATE cxx_std_20)
target_compile_definitions(rave_bench PRIVATE RAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rave_set_warnings(rave_bench)
rave_unity_build(rave_bench)
set_target_properties(rave_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
# The reader benchmark writes its RadarScenes sequence with the tests' data set writer.
if(TARGET rave_test_dataset_files)
  target_sources(rave_bench PRIVATE io_bench.cpp)
  target_link_libraries(rave_bench PRIVATE rave_test_dataset_files)
  target_compile_definitions(rave_bench PRIVATE RAVE_BENCH_IO)
endif()

# Every benchmark runs once (one iteration each) on sequences of 8 scans instead of 64 (40 s ->
# ~5 s, the longest test of the suite before): the timings are not checked here
# (docs/benchmarking.md), only that each benchmark's data and pipeline work. The pipeline
# benchmarks of the hard scenarios once aborted the whole run on data the bench made the wrong way.
if(RAVE_BUILD_TESTS)
  add_test(NAME bench.every_benchmark_runs COMMAND rave_bench --benchmark_min_time=0.001)
  set_tests_properties(bench.every_benchmark_runs PROPERTIES LABELS bench TIMEOUT 300
                       ENVIRONMENT RAVE_BENCH_SCANS=8)
  # A scan count that is not a number is an error naming the variable, before any benchmark runs.
  add_test(NAME bench.bad_scan_count_is_an_error_naming_it
           COMMAND sh -c "out=$(RAVE_BENCH_SCANS=64x \"$1\" --benchmark_filter=^none$ 2>&1); status=$?; echo \"$out\"; \
                          [ $status = 1 ] && echo \"$out\" | grep -q \"rave_bench: error: RAVE_BENCH_SCANS: .*found '64x'\""
                   sh $<TARGET_FILE:rave_bench>)
  set_tests_properties(bench.bad_scan_count_is_an_error_naming_it PROPERTIES LABELS bench)
  # Data the harness cannot build (here: a rig config that does not exist) is an error that names
  # the file and a non-zero exit, not std::terminate.
  add_test(NAME bench.data_it_cannot_build_is_an_error_naming_it
           COMMAND sh -c "out=$(RAVE_BENCH_RIG_CONFIG=/nonexistent/rig.toml \"$1\" \
                            --benchmark_filter=^none$ 2>&1); status=$?; echo \"$out\"; \
                          [ $status = 1 ] && echo \"$out\" | grep -q 'rave_bench: error: .*/nonexistent/rig.toml'"
                   sh $<TARGET_FILE:rave_bench>)
  set_tests_properties(bench.data_it_cannot_build_is_an_error_naming_it PROPERTIES LABELS bench)
endif()

# rave_ros_latency: rave_ros_node's publish -> twist latency over the loopback, with its own
# rosmaster (docs/benchmarking.md). C++17 with ROS headers, like the node.
if(TARGET rave_ros_harness)
  add_executable(rave_ros_latency ros_latency.cpp)
  target_link_libraries(rave_ros_latency PRIVATE rave_ros_harness rave_ros_adapter)
  set_target_properties(rave_ros_latency PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                        CXX_EXTENSIONS OFF RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
  target_compile_definitions(rave_ros_latency PRIVATE RAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(rave_ros_latency rave_ros_node rave_plugin_ransac rave_plugin_ls)
  rave_set_warnings(rave_ros_latency)
  if(RAVE_BUILD_TESTS)
    # That it runs and reports (bench/ros_latency_check.sh), not how fast: no CI run measured it.
    add_test(NAME bench.ros_latency_runs
             COMMAND sh "${CMAKE_CURRENT_SOURCE_DIR}/ros_latency_check.sh" $<TARGET_FILE:rave_ros_latency>)
    set_tests_properties(bench.ros_latency_runs PROPERTIES LABELS "bench;ros" TIMEOUT 120)
  endif()
endif()
