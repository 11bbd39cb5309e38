# Every folder here with a CMakeLists.txt is a plugin library (see rave_add_plugin). A new
# plugin is a new folder; nothing else changes. plugins/template builds out of tree against the
# installed package instead, so it is skipped here.
file(GLOB plugin_dirs LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "*")
list(SORT plugin_dirs)
foreach(dir IN LISTS plugin_dirs)
  if(NOT dir STREQUAL "template" AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
