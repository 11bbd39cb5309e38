# rave_ros_node: the ROS 1 adapter over rave::ScanStream (estimator_node.hpp).
#
# C++17: the ROS message headers do not compile as C++20 (cmake/FindRosbag.cmake). So rave::core
# comes through rave_ros_core_link, whose interface holds it as $<LINK_ONLY:...> (CMake honours
# that in an INTERFACE_LINK_LIBRARIES; in a target's own link list only from 3.27): its library
# and everything it links come along, but not its usage requirements, whose cxx_std_20 would make
# these files C++20. The include folder and Eigen they would have given are named instead; the
# rave headers these files include (scan_stream.hpp, motion/kinematics.hpp and what they include)
# are C++17-clean. rave_bag_source (C++17) holds the PointCloud2 decoder the node calls.
add_library(rave_ros_core_link INTERFACE)
target_link_libraries(rave_ros_core_link INTERFACE "$<LINK_ONLY:rave::core>")
add_library(rave_ros_adapter STATIC body_frame.cpp estimator_node.cpp messages.cpp node_options.cpp
            warm_up.cpp)
target_include_directories(rave_ros_adapter PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}"
                           "${PROJECT_SOURCE_DIR}/core/include")
target_link_libraries(rave_ros_adapter PUBLIC PkgConfig::RaveRos Eigen3::Eigen rave_bag_source
                      rave_ros_core_link)
set_target_properties(rave_ros_adapter PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
rave_set_warnings(rave_ros_adapter)
rave_unity_build(rave_ros_adapter)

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
