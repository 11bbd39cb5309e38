# rave_ros_node (core/ros): unit tests of its parts, and tests against a real rosmaster (label
# "ros": each test starts its own master on a free port and stops what it started).
if(NOT TARGET rave_ros_node)
  return()
endif()

# C++17 with ROS headers: rave_ros_adapter carries rave_core without its C++20 requirement.
function(rave_add_ros_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE rave_ros_adapter ${ARG_LIBRARIES} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}")  # tests/harness/*.hpp
  set_target_properties(${name} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_compile_definitions(${name} PRIVATE
    RAVE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data" RAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RAVE_BUILD_PLUGIN_DIR="${RAVE_BUILD_PLUGIN_DIR}" RAVE_ROS_NODE="$<TARGET_FILE:rave_ros_node>")
  rave_set_warnings(${name})
  target_compile_options(${name} PRIVATE ${RAVE_TEST_COMPILE_OPTIONS})  # tests/CMakeLists.txt
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

rave_add_ros_test(body_frame_test SOURCES body_frame_test.cpp LABELS unit)
rave_add_ros_test(warm_up_test SOURCES warm_up_test.cpp LABELS unit)

add_library(rave_ros_harness STATIC ros_harness.cpp)
target_link_libraries(rave_ros_harness PUBLIC PkgConfig::RaveRos)
target_include_directories(rave_ros_harness PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(rave_ros_harness PRIVATE RAVE_ROS_NODE="$<TARGET_FILE:rave_ros_node>")
set_target_properties(rave_ros_harness PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
rave_set_warnings(rave_ros_harness)

rave_add_ros_test(node_test SOURCES node_test.cpp LIBRARIES rave_ros_harness Rosbag::Rosbag LABELS ros)
add_dependencies(node_test rave_ros_node rave_plugin_ransac rave_plugin_ls rave_plugin_mlesac)
