# A rave plugin built outside the rave source tree, against the installed package:
#
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/rave/is/installed
#   cmake --build build
#   RAVE_PLUGIN_PATH=$PWD/build/plugins rave plugins
#
# Copy this folder, rename the project and the plugin (here "lmeds"), and replace the sources.
cmake_minimum_required(VERSION 3.22)
project(rave_lmeds VERSION 1.0.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# rave::sdk (the C ABI, the header-only SDK, Eigen) and rave_add_plugin().
find_package(rave 0.1 REQUIRED)

# Writes build/plugins/librave_lmeds.so (MODULE, one exported symbol, -z defs) and installs it
# to <prefix>/lib/rave/plugins, where a rave installed under the same prefix finds it.
rave_add_plugin(lmeds SOURCES plugin.cpp lmeds.cpp)

# The plugin's tests: rave's conformance suite through its gtest adapter (one test per check,
# rave/conformance/gtest.hpp), run by `ctest --test-dir build`. Built when GoogleTest is found.
option(LMEDS_BUILD_TESTS "Build the plugin's tests (needs GoogleTest)" ON)
if(LMEDS_BUILD_TESTS)
  find_package(GTest)
  if(GTest_FOUND)
    enable_testing()
    include(GoogleTest)
    add_executable(lmeds_test tests/lmeds_test.cpp)
    target_link_libraries(lmeds_test PRIVATE rave::conformance GTest::gtest_main)
    target_compile_definitions(lmeds_test PRIVATE
      LMEDS_LIBRARY="$<TARGET_FILE:rave_plugin_lmeds>")
    add_dependencies(lmeds_test rave_plugin_lmeds)
    gtest_discover_tests(lmeds_test DISCOVERY_TIMEOUT 60)
  else()
    message(STATUS "GoogleTest not found: lmeds_test is not built")
  endif()
endif()
