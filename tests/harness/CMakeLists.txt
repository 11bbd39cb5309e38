# The data sources behind rave::io::open_source (synthetic, .bin, ROS bags) and the CLI on them.
set(harness_sources synthetic_source_test.cpp bin_source_test.cpp experiment_cli_test.cpp)
set(harness_libraries rave::core)

if(RAVE_WITH_ROSBAG)
  # C++17: the ROS message headers do not compile as C++20 (cmake/FindRosbag.cmake).
  add_library(rave_test_bag_writer STATIC bag_writer.cpp)
  target_link_libraries(rave_test_bag_writer PUBLIC Eigen3::Eigen PRIVATE Rosbag::Rosbag)
  set_target_properties(rave_test_bag_writer PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                        CXX_EXTENSIONS OFF)
  rave_set_warnings(rave_test_bag_writer)
  list(APPEND harness_sources bag_truth_test.cpp bag_check_test.cpp bag_source_test.cpp)
  list(APPEND harness_libraries rave_test_bag_writer)
endif()

rave_add_test(harness_test SOURCES ${harness_sources} LIBRARIES ${harness_libraries})
target_compile_definitions(harness_test PRIVATE RAVE_EXECUTABLE="$<TARGET_FILE:rave>")
add_dependencies(harness_test rave)
