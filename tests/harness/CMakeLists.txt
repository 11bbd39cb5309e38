# The data sources behind rave::io::open_source (synthetic, .bin, ROS bags) and the CLI on them.
rave_add_test(synthetic_source_test SOURCES synthetic_source_test.cpp LIBRARIES rave::core)
rave_add_test(bin_source_test SOURCES bin_source_test.cpp LIBRARIES rave::core)

rave_add_test(experiment_cli_test SOURCES experiment_cli_test.cpp LIBRARIES rave::core)
target_compile_definitions(experiment_cli_test PRIVATE RAVE_EXECUTABLE="$<TARGET_FILE:rave>"
                           RAVE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
add_dependencies(experiment_cli_test rave)

if(RAVE_WITH_ROSBAG)
  # C++17: the ROS message headers do not compile as C++20 (cmake/FindRosbag.cmake).
  add_library(rave_test_bag_writer STATIC bag_writer.cpp)
  target_link_libraries(rave_test_bag_writer PUBLIC Eigen3::Eigen PRIVATE Rosbag::Rosbag)
  set_target_properties(rave_test_bag_writer PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                        CXX_EXTENSIONS OFF)
  rave_set_warnings(rave_test_bag_writer)
  rave_add_test(bag_truth_test SOURCES bag_truth_test.cpp LIBRARIES rave::core)
  rave_add_test(bag_check_test SOURCES bag_check_test.cpp LIBRARIES rave::core rave_test_bag_writer)
  rave_add_test(bag_source_test SOURCES bag_source_test.cpp LIBRARIES rave::core rave_test_bag_writer)
  target_compile_definitions(bag_source_test PRIVATE RAVE_EXECUTABLE="$<TARGET_FILE:rave>"
                             RAVE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  add_dependencies(bag_source_test rave)
endif()
