# The host library: I/O, configuration, plugin loading, the pipeline stages and scoring.
add_library(rave_core STATIC
  src/config/config.cpp
  src/eval/eval.cpp
  src/eval/trajectory.cpp
  src/io/atomic_file.cpp
  src/io/bin_source.cpp
  src/io/csv.cpp
  src/io/estimates_csv.cpp
  src/io/scan_source.cpp
  src/io/scans_csv.cpp
  src/io/synthetic_source.cpp
  src/motion/body_csv.cpp
  src/motion/dead_reckoning.cpp
  src/motion/fusion.cpp
  src/motion/kinematics.cpp
  src/motion/rig.cpp
  src/motion/rig_estimator.cpp
  src/motion/trajectory_io.cpp
  src/pipeline/feasibility_filter.cpp
  src/pipeline/gate.cpp
  src/pipeline/pipeline.cpp
  src/pipeline/zero_velocity.cpp
  src/plugins/loader.cpp)
add_library(rave::core ALIAS rave_core)
target_link_libraries(rave_core PUBLIC rave::sdk rave::synthetic tomlplusplus::tomlplusplus ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_features(rave_core PUBLIC cxx_std_20)
target_compile_definitions(rave_core PRIVATE RAVE_BUILD_PLUGIN_DIR="${RAVE_BUILD_PLUGIN_DIR}")
rave_set_warnings(rave_core)

# The ROS 1 bag reader (optional). The ROS message headers do not compile as C++20
# (cmake/FindRosbag.cmake), so the reader is a C++17 library of its own.
find_package(Rosbag QUIET)
option(RAVE_WITH_ROSBAG "Read ROS 1 bags (needs librosbag-storage-dev)" ${Rosbag_FOUND})
if(RAVE_WITH_ROSBAG AND NOT Rosbag_FOUND)
  message(FATAL_ERROR "rave: RAVE_WITH_ROSBAG=ON but rosbag_storage was not found. Install the Debian "
          "packages librosbag-storage-dev libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev, or "
          "configure with -DRAVE_WITH_ROSBAG=OFF")
elseif(RAVE_WITH_ROSBAG)
  # bag_source_truth.cpp (frame conversions, no ROS headers) lives here too: the reader calls it,
  # and a static library must not call back into rave_core, which links it.
  # bag_check.cpp checks a bag's structure before librosbag reads it and decompresses its chunks
  # itself (libbz2, and roslz4 from Rosbag::Rosbag).
  find_package(BZip2 REQUIRED)
  add_library(rave_bag_source STATIC src/io/bag_source.cpp src/io/bag_source_truth.cpp src/io/bag_check.cpp)
  target_include_directories(rave_bag_source PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(rave_bag_source PUBLIC Eigen3::Eigen PRIVATE Rosbag::Rosbag BZip2::BZip2)
  set_target_properties(rave_bag_source PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                        CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
  rave_set_warnings(rave_bag_source)
  target_link_libraries(rave_core PRIVATE rave_bag_source)
  target_compile_definitions(rave_core PRIVATE RAVE_WITH_ROSBAG)
  message(STATUS "rave: ROS 1 bag reader enabled")
else()
  message(STATUS "rave: ROS 1 bag reader disabled (RAVE_WITH_ROSBAG=OFF or librosbag-storage-dev "
          "not found); .bag files will be refused with a message")
endif()

# The command-line tool.
add_executable(rave cli/main.cpp cli/estimate.cpp cli/eval.cpp cli/plugins.cpp cli/plugin_check.cpp)
target_sources(rave PRIVATE cli/experiment.cpp)
target_sources(rave PRIVATE cli/odometry.cpp cli/rig_estimate.cpp)
target_link_libraries(rave PRIVATE rave::core rave::synthetic)
rave_set_warnings(rave)
set_target_properties(rave PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
install(TARGETS rave RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
