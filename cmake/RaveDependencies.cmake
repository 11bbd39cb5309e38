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
