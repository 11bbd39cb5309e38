# FindRosbag.cmake - Debian's ROS 1 bag storage library (package librosbag-storage-dev) with the
# message headers rave reads (libsensor-msgs-dev, libgeometry-msgs-dev, libnav-msgs-dev).
#
# Debian ships rosbag_storage without a CMake config, and its headers pull in pluginlib,
# class_loader, rcpputils, rcutils and ament_index_cpp from their own include folders, so this
# module gathers them into one imported target:
#
#   Rosbag::Rosbag   include folders (SYSTEM for consumers: the ROS headers are not -Wpedantic
#                    clean) and the libraries rosbag_storage roscpp_serialization rostime
#                    cpp_common console_bridge roslz4 class_loader boost_filesystem.
#
# Result variables: Rosbag_FOUND, Rosbag_INCLUDE_DIRS, Rosbag_LIBRARIES.
#
# Note for users of the target: the generated ROS 1 message headers (genmsg) use
# std::allocator<void>::rebind, which C++20 removed, so a translation unit that includes
# sensor_msgs/*.h must be compiled as C++17.

find_path(Rosbag_INCLUDE_DIR rosbag/bag.h)
find_path(Rosbag_SENSOR_MSGS_INCLUDE_DIR sensor_msgs/PointCloud2.h)
find_path(Rosbag_GEOMETRY_MSGS_INCLUDE_DIR geometry_msgs/TwistStamped.h)
find_path(Rosbag_NAV_MSGS_INCLUDE_DIR nav_msgs/Odometry.h)

set(_rosbag_extra_include_dirs)
set(_rosbag_missing)
foreach(_dir pluginlib class_loader rcpputils rcutils ament_index_cpp)
  find_path(Rosbag_${_dir}_INCLUDE_DIR NAMES ${_dir} PATH_SUFFIXES include)
  if(Rosbag_${_dir}_INCLUDE_DIR)
    list(APPEND _rosbag_extra_include_dirs "${Rosbag_${_dir}_INCLUDE_DIR}/${_dir}")
  else()
    list(APPEND _rosbag_missing "include/${_dir}")
  endif()
  mark_as_advanced(Rosbag_${_dir}_INCLUDE_DIR)
endforeach()

set(_rosbag_libraries)
foreach(_lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge roslz4
             class_loader boost_filesystem)
  find_library(Rosbag_${_lib}_LIBRARY NAMES ${_lib})
  if(Rosbag_${_lib}_LIBRARY)
    list(APPEND _rosbag_libraries "${Rosbag_${_lib}_LIBRARY}")
  else()
    list(APPEND _rosbag_missing "lib${_lib}")
  endif()
  mark_as_advanced(Rosbag_${_lib}_LIBRARY)
endforeach()

list(JOIN _rosbag_missing ", " _rosbag_missing_text)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Rosbag
  REQUIRED_VARS Rosbag_INCLUDE_DIR Rosbag_SENSOR_MSGS_INCLUDE_DIR
                Rosbag_GEOMETRY_MSGS_INCLUDE_DIR Rosbag_NAV_MSGS_INCLUDE_DIR _rosbag_libraries
  REASON_FAILURE_MESSAGE "missing: ${_rosbag_missing_text}. On Debian 12: apt-get install librosbag-storage-dev libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev")
if(_rosbag_missing)
  set(Rosbag_FOUND FALSE)
endif()
mark_as_advanced(Rosbag_INCLUDE_DIR Rosbag_SENSOR_MSGS_INCLUDE_DIR
                 Rosbag_GEOMETRY_MSGS_INCLUDE_DIR Rosbag_NAV_MSGS_INCLUDE_DIR)

if(Rosbag_FOUND)
  set(Rosbag_INCLUDE_DIRS "${Rosbag_INCLUDE_DIR}" ${_rosbag_extra_include_dirs})
  list(REMOVE_DUPLICATES Rosbag_INCLUDE_DIRS)
  set(Rosbag_LIBRARIES ${_rosbag_libraries})
  if(NOT TARGET Rosbag::Rosbag)
    add_library(Rosbag::Rosbag INTERFACE IMPORTED GLOBAL)
    # GLOBAL: the tests use it too. Include folders of an IMPORTED target are SYSTEM folders
    # for its consumers.
    set_target_properties(Rosbag::Rosbag PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${Rosbag_INCLUDE_DIRS}"
      INTERFACE_LINK_LIBRARIES "${Rosbag_LIBRARIES}")
  endif()
endif()
