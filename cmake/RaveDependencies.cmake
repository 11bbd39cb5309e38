# Finds every dependency of rave. Each is a Debian 12 package; the message names it.
function(rave_require found package)
  if(NOT ${found})
    message(FATAL_ERROR "rave: ${ARGN} not found. Install the Debian package: apt-get install ${package}")
  endif()
endfunction()

find_package(Threads REQUIRED)

find_package(Eigen3 3.3 QUIET NO_MODULE)
rave_require(Eigen3_FOUND libeigen3-dev "Eigen3 (>= 3.3)")

find_package(tomlplusplus 3 QUIET)
rave_require(tomlplusplus_FOUND libtomlplusplus-dev "toml++ (>= 3)")

find_package(HDF5 QUIET COMPONENTS C)
rave_require(HDF5_FOUND libhdf5-dev "HDF5 (the C library, for RadarScenes)")

find_package(nlohmann_json 3 QUIET)
rave_require(nlohmann_json_FOUND nlohmann-json3-dev "nlohmann::json (>= 3, for nuScenes and RadarScenes JSON)")

find_package(Boost 1.74 QUIET CONFIG)
rave_require(Boost_FOUND libboost-dev "Boost (>= 1.74; Boost.Math, header-only, for the experiment statistics)")

find_package(Ceres QUIET)
rave_require(Ceres_FOUND libceres-dev "Ceres Solver")

find_package(NLopt QUIET)
rave_require(NLopt_FOUND libnlopt-cxx-dev "NLopt")

if(RAVE_BUILD_TESTS)
  find_package(GTest QUIET)
  rave_require(GTest_FOUND "libgtest-dev libgmock-dev" "GoogleTest")
  if(NOT TARGET GTest::gmock)
    message(FATAL_ERROR "rave: GoogleMock not found. Install the Debian package: apt-get install libgmock-dev")
  endif()
endif()

if(RAVE_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  rave_require(benchmark_FOUND libbenchmark-dev "Google Benchmark")
endif()

# The ROS 1 node (core/ros/, optional): roscpp and diagnostic_updater through their pkg-config
# files (Debian ships no CMake configs for them), plus rosmaster for the tests that run it.
# RAVE_WITH_ROS defaults to ON when they are found; ON without them is an error naming the packages.
set(RAVE_ROS_PACKAGES "libroscpp-dev libdiagnostic-updater-dev libsensor-msgs-dev libgeometry-msgs-dev python3-rosmaster")
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(RaveRos QUIET IMPORTED_TARGET roscpp diagnostic_updater)
endif()
find_program(RAVE_ROSMASTER rosmaster)
set(_rave_ros_found OFF)
if(RaveRos_FOUND AND RAVE_ROSMASTER)
  set(_rave_ros_found ON)
endif()
option(RAVE_WITH_ROS "Build rave_ros_node (needs the ROS 1 packages, see tools/install-dependencies.sh)" ${_rave_ros_found})
if(RAVE_WITH_ROS AND NOT _rave_ros_found)
  message(FATAL_ERROR "rave: RAVE_WITH_ROS=ON but roscpp, diagnostic_updater or rosmaster was not found. "
          "Install the Debian packages: apt-get install ${RAVE_ROS_PACKAGES}, or configure with -DRAVE_WITH_ROS=OFF")
endif()
