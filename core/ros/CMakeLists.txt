# rave_ros_node: the ROS 1 adapter over rave::ScanStream (estimator_node.hpp).
#
# C++17: the ROS message headers do not compile as C++20 (cmake/FindRosbag.cmake). rave_core is
# linked by its file (and its own link dependencies named) so that its C++20 usage requirement
# does not reach these files; the rave headers they include (scan_stream.hpp and what it
# includes) are C++17-clean.
add_library(rave_ros_adapter STATIC body_frame.cpp estimator_node.cpp messages.cpp node_options.cpp)
target_include_directories(rave_ros_adapter PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}"
                           "${PROJECT_SOURCE_DIR}/core/include")
target_link_libraries(rave_ros_adapter PUBLIC PkgConfig::RaveRos Eigen3::Eigen
                      "$<TARGET_FILE:rave_core>" "$<TARGET_FILE:rave_toml>" "$<TARGET_FILE:rave_plugin_client>"
                      "$<TARGET_FILE:rave_synthetic>" rave_bag_source HDF5::HDF5
                      tomlplusplus::tomlplusplus ${CMAKE_DL_LIBS} Threads::Threads)
add_dependencies(rave_ros_adapter rave_core rave_toml rave_plugin_client rave_synthetic)
set_target_properties(rave_ros_adapter PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
rave_set_warnings(rave_ros_adapter)

add_executable(rave_ros_node main.cpp)
target_link_libraries(rave_ros_node PRIVATE rave_ros_adapter)
set_target_properties(rave_ros_node PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF
                      RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
rave_set_warnings(rave_ros_node)
install(TARGETS rave_ros_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES launch/rave.launch DESTINATION ${CMAKE_INSTALL_DATADIR}/rave/launch)

# The build as a ROS package "rave" (ROS_PACKAGE_PATH=<build>/ros) for roslaunch and rosrun:
# Debian's ROS has no catkin workspace for rave, and rospack finds a package by its package.xml.
configure_file(package.xml.in "${CMAKE_BINARY_DIR}/ros/rave/package.xml" @ONLY)
add_custom_command(TARGET rave_ros_node POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E create_symlink "$<TARGET_FILE:rave_ros_node>"
          "${CMAKE_BINARY_DIR}/ros/rave/rave_ros_node")
