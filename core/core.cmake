# The host's side of the plugin ABI: the loader, the typed client and the output check. A library
# of its own so that the conformance suite, installed for plugin authors, needs nothing else of
# the host.
add_library(rave_plugin_client STATIC
  src/plugins/abi_text.cpp
  src/plugins/client.cpp
  src/plugins/linear_model.cpp
  src/plugins/loader.cpp
  src/plugins/validate.cpp)
add_library(rave::plugin_client ALIAS rave_plugin_client)
set_target_properties(rave_plugin_client PROPERTIES EXPORT_NAME plugin_client
                      POSITION_INDEPENDENT_CODE ON)
target_link_libraries(rave_plugin_client PUBLIC rave::sdk ${CMAKE_DL_LIBS})
target_compile_features(rave_plugin_client PUBLIC cxx_std_20)
target_compile_definitions(rave_plugin_client PRIVATE RAVE_BUILD_PLUGIN_DIR="${RAVE_BUILD_PLUGIN_DIR}")
rave_set_warnings(rave_plugin_client)
rave_unity_build(rave_plugin_client)

# The one TOML reading layer (rave/config/toml_table.hpp): the host's config and experiment
# readers and the conformance suite's option defaults all read through it.
add_library(rave_toml STATIC src/config/toml_table.cpp)
add_library(rave::toml ALIAS rave_toml)
set_target_properties(rave_toml PROPERTIES EXPORT_NAME toml POSITION_INDEPENDENT_CODE ON)
target_include_directories(rave_toml PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rave_toml PUBLIC rave::abi tomlplusplus::tomlplusplus)
target_compile_features(rave_toml PUBLIC cxx_std_20)
rave_set_warnings(rave_toml)

# The conformance suite of the ABI (rave plugin-check, and plugin authors' gtests through
# rave/conformance/gtest.hpp). toml++ reads the option defaults; Debian's is a compiled library,
# so the installed package finds it too (raveConfig.cmake).
add_library(rave_conformance STATIC
  src/conformance/answers.cpp
  src/conformance/isolation.cpp
  src/conformance/option_defaults.cpp
  src/conformance/plugin_checks.cpp
  src/conformance/problems.cpp
  src/conformance/suite.cpp)
add_library(rave::conformance ALIAS rave_conformance)
set_target_properties(rave_conformance PROPERTIES EXPORT_NAME conformance
                      POSITION_INDEPENDENT_CODE ON)
target_link_libraries(rave_conformance PUBLIC rave::plugin_client rave::synthetic Threads::Threads
                      PRIVATE rave::toml)
rave_set_warnings(rave_conformance)
rave_unity_build(rave_conformance)

# The host library: I/O, configuration, the pipeline stages and scoring.
add_library(rave_core STATIC
  src/config/config.cpp
  src/eval/clock_offset.cpp
  src/eval/eval.cpp
  src/experiment/cell_store.cpp
  src/experiment/execute.cpp
  src/experiment/fingerprint.cpp
  src/experiment/isolated_cells.cpp
  src/experiment/merge.cpp
  src/experiment/odometry.cpp
  src/experiment/progress.cpp
  src/experiment/reports.cpp
  src/experiment/run_sequence.cpp
  src/experiment/runner.cpp
  src/experiment/schema.cpp
  src/experiment/statistics.cpp
  src/experiment/sweep.cpp
  src/experiment/shard.cpp
  src/eval/oracle.cpp
  src/eval/statistics.cpp
  src/eval/trajectory.cpp
  src/io/atomic_file.cpp
  src/io/bin_source.cpp
  src/io/csv.cpp
  src/io/estimates_csv.cpp
  src/io/number_format.cpp
  src/io/json_fields.cpp
  src/io/nuscenes.cpp
  src/io/pcd.cpp
  src/io/radarscenes.cpp
  src/io/rig.cpp
  src/io/scan_source.cpp
  src/io/scans_csv.cpp
  src/io/sequence_pattern.cpp
  src/io/synthetic_source.cpp
  src/motion/body_csv.cpp
  src/motion/body_filter.cpp
  src/motion/dead_reckoning.cpp
  src/motion/detection_fusion.cpp
  src/motion/fusion.cpp
  src/motion/heading_aid.cpp
  src/motion/kinematics.cpp
  src/rig.cpp
  src/motion/mounting_calibration.cpp
  src/motion/planar_transform.cpp
  src/motion/rig_estimator.cpp
  src/motion/rig_model.cpp
  src/motion/scan_registration.cpp
  src/motion/trajectory_io.cpp
  src/pipeline/feasibility_filter.cpp
  src/pipeline/gate.cpp
  src/pipeline/mode_selection.cpp
  src/pipeline/noise_model.cpp
  src/pipeline/pipeline.cpp
  src/pipeline/scan_stream.cpp
  src/pipeline/zero_velocity.cpp)
add_library(rave::core ALIAS rave_core)
target_link_libraries(rave_core PUBLIC rave::toml rave::plugin_client rave::sdk rave::synthetic tomlplusplus::tomlplusplus ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_features(rave_core PUBLIC cxx_std_20)
# RAVE_SOURCE_TOOLS_DIR: where `rave experiment --plots` finds tools/plot_experiment.py when the
# build tree is not inside the source tree (cmake -B /elsewhere), as the plugin folder is found.
target_compile_definitions(rave_core PRIVATE RAVE_BUILD_PLUGIN_DIR="${RAVE_BUILD_PLUGIN_DIR}"
                           RAVE_VERSION_STRING="${PROJECT_VERSION}"
                           RAVE_SOURCE_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")
rave_set_warnings(rave_core)
rave_unity_build(rave_core)
# The pipeline's own SIMD reduction (the inlier geometry, `#pragma omp simd` in pipeline.cpp; no
# OpenMP runtime). The plugins' SDK flags are theirs alone (rave_plugin_compile_options).
target_compile_options(rave_core PRIVATE -fopenmp-simd)
# The data set readers: RadarScenes' HDF5 through the HDF5 C library, nuScenes' JSON tables
# through nlohmann::json (header-only, private: no JSON type crosses rave's headers).
target_link_libraries(rave_core PRIVATE HDF5::HDF5 nlohmann_json::nlohmann_json)
# Student's t quantiles of the experiment statistics (src/eval/statistics.cpp): Boost.Math,
# header-only and private (no Boost type crosses rave's headers).
target_link_libraries(rave_core PRIVATE Boost::headers)

# The ROS 1 bag reader (optional). The ROS message headers do not compile as C++20
# (cmake/FindRosbag.cmake), so the reader is a C++17 library of its own.
find_package(Rosbag QUIET)
option(RAVE_WITH_ROSBAG "Read ROS 1 bags (needs librosbag-storage-dev)" ${Rosbag_FOUND})
if(RAVE_WITH_ROSBAG AND NOT Rosbag_FOUND)
  message(FATAL_ERROR "rave: RAVE_WITH_ROSBAG=ON but rosbag_storage was not found. Install the Debian "
          "packages librosbag-storage-dev libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev, or "
          "configure with -DRAVE_WITH_ROSBAG=OFF")
elseif(RAVE_WITH_ROSBAG)
  # bag_source_truth.cpp (frame conversions, no ROS headers) lives here too: the reader calls it.
  # bag_check.cpp checks a bag's structure before librosbag reads it and decompresses its chunks
  # itself (libbz2, and roslz4 from Rosbag::Rosbag).
  find_package(BZip2 REQUIRED)
  add_library(rave_bag_source STATIC src/io/bag_source.cpp src/io/bag_source_truth.cpp src/io/bag_check.cpp
              src/io/pointcloud2.cpp)
  target_include_directories(rave_bag_source PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(rave_bag_source PUBLIC Eigen3::Eigen PRIVATE Rosbag::Rosbag BZip2::BZip2)
  # The reader calls back into rave_core for a bag's --truth CSV (read_truth_csv), so the two
  # static libraries need each other; declared, CMake lists them twice on each link line. Left
  # undeclared, a link worked only while it pulled in rave_core's object for other reasons (a
  # unity batch of this library is one object: a test that needs the truth conversions pulls in
  # the whole reader). LINK_ONLY and INTERFACE: rave_core's cxx_std_20 must not reach these
  # C++17 files (cmake/FindRosbag.cmake).
  target_link_libraries(rave_bag_source INTERFACE "$<LINK_ONLY:rave_core>")
  set_target_properties(rave_bag_source PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                        CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
  rave_set_warnings(rave_bag_source)
  rave_unity_build(rave_bag_source)
  target_link_libraries(rave_core PRIVATE rave_bag_source)
  target_compile_definitions(rave_core PRIVATE RAVE_WITH_ROSBAG)
  message(STATUS "rave: ROS 1 bag reader enabled")
else()
  message(STATUS "rave: ROS 1 bag reader disabled (RAVE_WITH_ROSBAG=OFF or librosbag-storage-dev "
          "not found); .bag files will be refused with a message")
endif()

# The command-line tool.
add_executable(rave cli/main.cpp cli/convert.cpp cli/estimate.cpp cli/eval.cpp cli/plugins.cpp cli/plugin_check.cpp)
target_sources(rave PRIVATE cli/experiment.cpp cli/experiment_merge.cpp)
target_sources(rave PRIVATE cli/odometry.cpp cli/rig_estimate.cpp)
target_link_libraries(rave PRIVATE rave::core rave::conformance rave::synthetic)
rave_set_warnings(rave)
rave_unity_build(rave)
set_target_properties(rave PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
install(TARGETS rave RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The ROS 1 node (cmake/RaveDependencies.cmake finds roscpp); it decodes clouds with the bag
# reader's decoder, so it needs that library too.
if(RAVE_WITH_ROS AND RAVE_WITH_ROSBAG)
  add_subdirectory(ros)
  message(STATUS "rave: rave_ros_node enabled")
elseif(RAVE_WITH_ROS)
  message(FATAL_ERROR "rave: RAVE_WITH_ROS=ON needs the bag reader (RAVE_WITH_ROSBAG): its PointCloud2 decoder")
endif()
