include(GoogleTest)

# The definitions every test is compiled with (rave_add_test); the precompiled header below is
# built with exactly these, so that every test can use it.
set(RAVE_TEST_DEFINITIONS
  RAVE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  RAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RAVE_BUILD_PLUGIN_DIR="${RAVE_BUILD_PLUGIN_DIR}")

# Build time: a test's own code is small, and most of its compile time went to parsing
# GoogleTest, GoogleMock, Eigen and the standard library again for each of the 50-odd test
# files. They are parsed once, into one precompiled header that every rave_add_test() target
# reuses (REUSE_FROM: same compiler flags, definitions and libraries as the tests; a test's own
# extra definitions do not touch these headers). Only third-party and standard headers go in, so
# a change to rave's headers never rebuilds it. -DCMAKE_DISABLE_PRECOMPILE_HEADERS=ON turns it
# off (e.g. to check that a test includes what it uses).
# Extra compile options of the tests' own code only (the test executables, their precompiled
# header and the test-only plugins), never of the library and plugins they test. By default -O0:
# the tests' own code needs no optimisation, and it is most of the build. In the release build
# (2 cores, Ninja, no ccache, 2026-12-17) the tests' objects compile in 200 s of CPU instead of
# 314 s at -O3, the whole build in 312 s instead of 351 s, and ctest takes the same 47 s. The
# sanitized build (tests/configure_sanitized.sh) also takes the libFuzzer coverage off them (no
# fuzzer links them; 8 % of their compile time there); at -O0 its tests compile in 246 s of CPU
# instead of 411 s at -O1, the whole build in 381 s instead of 471 s, and its ctest takes 87 s
# instead of 62 s. The price: the flow-based warnings (-Wmaybe-uninitialized) need optimisation,
# so the tests' own code does not get them.
# A test whose own code is a workload (a search written for the test) keeps that code in a
# library of its own, compiled with RAVE_TEST_WORKLOAD_COMPILE_OPTIONS instead
# (tests/core/msac_modes.hpp: 5 s at -O1, 208 s at -O0 under ASan), whose hot loop uses no inline
# function that a test file uses too: the linker keeps one copy of such a function, and it may be
# the test's unoptimised one.
set(RAVE_TEST_COMPILE_OPTIONS "-O0" CACHE STRING "Compile options of the tests' own code only")
set(RAVE_TEST_WORKLOAD_COMPILE_OPTIONS "" CACHE STRING
    "Compile options of the workloads written for tests (test libraries that must run fast)")

file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/rave_test_pch.cpp"
  CONTENT "// The target that owns the tests' precompiled header (tests/CMakeLists.txt).\n")
add_library(rave_test_pch OBJECT "${CMAKE_CURRENT_BINARY_DIR}/rave_test_pch.cpp")
target_link_libraries(rave_test_pch PRIVATE GTest::gtest GTest::gmock Eigen3::Eigen)
target_compile_features(rave_test_pch PRIVATE cxx_std_20)
target_compile_definitions(rave_test_pch PRIVATE ${RAVE_TEST_DEFINITIONS})
rave_set_warnings(rave_test_pch)
target_compile_options(rave_test_pch PRIVATE ${RAVE_TEST_COMPILE_OPTIONS})
target_precompile_headers(rave_test_pch PRIVATE
  <gtest/gtest.h> <gmock/gmock.h> <Eigen/Dense>
  <algorithm> <array> <cmath> <cstddef> <cstdint> <cstdio> <cstdlib> <cstring> <filesystem>
  <fstream> <functional> <limits> <map> <memory> <numbers> <optional> <set> <span> <sstream>
  <stdexcept> <string> <string_view> <utility> <vector>)

# rave_add_test(<name> SOURCES <files...> [LIBRARIES <targets...>] [LABELS <labels...>])
# One executable per part of the pipeline (a folder of tests/), its TEST()s registered with ctest
# one by one, compiled with the tests' precompiled header (rave_test_pch above).
# Build time: the test files of one executable compile as one unity batch (rave_unity_build,
# BATCH_SIZE 0). Each file alone spent most of its time instantiating the same Eigen, GoogleTest
# and rave templates again (four motion tests: 20 s one by one, 7.5 s as one batch), and the
# 60-odd test executables were as many links. One batch per executable also makes two files that
# define the same name a compile error instead of a silent ODR violation: file-local names say
# what they are (kRigToml, not kToml), and a helper that two files need lives in a header.
# LABELS: "accuracy" for the regression accuracy suite (ctest -L accuracy); such tests get an
# executable of their own, since every test of an executable carries its labels.
function(rave_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_features(${name} PRIVATE cxx_std_20)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")
  target_compile_definitions(${name} PRIVATE ${RAVE_TEST_DEFINITIONS})
  rave_set_warnings(${name})
  target_compile_options(${name} PRIVATE ${RAVE_TEST_COMPILE_OPTIONS})
  target_precompile_headers(${name} REUSE_FROM rave_test_pch)
  rave_unity_build(${name} BATCH_SIZE 0)
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endfunction()

# Each folder with a CMakeLists.txt groups the tests of one part of the pipeline.
file(GLOB test_dirs LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "*")
list(SORT test_dirs)
foreach(dir IN LISTS test_dirs)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
