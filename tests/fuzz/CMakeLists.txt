# libFuzzer targets (clang only). Off in a normal build: tests/fuzz/run.sh builds them in the
# sanitized build that tests/sanitize.sh uses too (tests/configure_sanitized.sh: clang,
# RAVE_BUILD_FUZZERS=ON, ASan and UBSan) and runs each for a bounded time on the committed corpus
# (corpus/<target>/).
option(RAVE_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
if(NOT RAVE_BUILD_FUZZERS)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "rave: RAVE_BUILD_FUZZERS needs clang (libFuzzer), found ${CMAKE_CXX_COMPILER_ID}")
endif()

function(rave_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES})
  target_compile_features(${name} PRIVATE cxx_std_20)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  rave_set_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/fuzz")
endfunction()

rave_add_fuzzer(fuzz_csv SOURCES fuzz_csv.cpp LIBRARIES rave::core)
rave_add_fuzzer(fuzz_config SOURCES fuzz_config.cpp LIBRARIES rave::core)
rave_add_fuzzer(fuzz_pipeline SOURCES fuzz_pipeline.cpp LIBRARIES rave::core)
target_compile_definitions(fuzz_pipeline PRIVATE RAVE_FUZZ_PLUGIN_DIR="${RAVE_BUILD_PLUGIN_DIR}")
add_dependencies(fuzz_pipeline rave_plugin_ransac rave_plugin_ls)
rave_add_fuzzer(fuzz_radarscenes SOURCES fuzz_radarscenes.cpp LIBRARIES rave::core)
rave_add_fuzzer(fuzz_nuscenes SOURCES fuzz_nuscenes.cpp LIBRARIES rave::core rave_test_dataset_files)

if(RAVE_WITH_ROSBAG)
  rave_add_fuzzer(fuzz_bag SOURCES fuzz_bag.cpp LIBRARIES rave::core)
  # The seed bags are written with the rosbag API by the tests' BagWriter (tests/harness); built
  # only on request, to refresh corpus/bag/ (see make_bag_seeds.cpp).
  add_executable(make_bag_seeds EXCLUDE_FROM_ALL make_bag_seeds.cpp)
  target_link_libraries(make_bag_seeds PRIVATE rave_test_bag_writer)
  target_include_directories(make_bag_seeds PRIVATE "${PROJECT_SOURCE_DIR}")
  target_compile_features(make_bag_seeds PRIVATE cxx_std_20)
  rave_set_warnings(make_bag_seeds)
  set_target_properties(make_bag_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/fuzz")
endif()
