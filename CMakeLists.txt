cmake_minimum_required(VERSION 3.22)
project(rave VERSION 0.1.0 DESCRIPTION "Radar ego-velocity estimation and benchmarking" LANGUAGES C CXX)

option(RAVE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RAVE_BUILD_BENCHMARKS "Build the Google Benchmark harness" ON)
# Build time: the targets of many sources (rave_core above all) compile them in batches, one
# compiler run per batch of files (CMake's unity build, rave_unity_build() in
# cmake/RaveTargets.cmake), so that Eigen, the standard library and rave's own headers are parsed
# and instantiated once per batch instead of once per file. One switch for every build (the
# release build, the sanitized one of tests/sanitize.sh, the install test's template build);
# OFF compiles each file on its own (e.g. to check that a file includes what it uses).
option(RAVE_UNITY_BUILD "Compile multi-file targets in unity batches (faster clean builds)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

# Every dependency is found here, up front, so that a missing Debian package fails the configure
# step with the package to install rather than a compile error later.
include(RaveDependencies)
include(RaveTargets)

# Plugins are built into one folder so the host finds them there without installation.
set(RAVE_BUILD_PLUGIN_DIR "${CMAKE_BINARY_DIR}/plugins" CACHE INTERNAL "")
set(RAVE_INSTALL_PLUGIN_DIR "${CMAKE_INSTALL_LIBDIR}/rave/plugins")

add_subdirectory(core)
add_subdirectory(plugins)
include(RaveInstall)

if(RAVE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RAVE_BUILD_BENCHMARKS AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
