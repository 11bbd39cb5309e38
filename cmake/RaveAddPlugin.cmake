# rave_add_plugin() for plugins built outside the rave source tree, against the installed
# package (find_package(rave)). The in-tree plugins use the rave_add_plugin of RaveTargets.cmake,
# which differs only in where the library is written and installed.
#
# rave_add_plugin(<name> SOURCES <files...> [LIBRARIES <targets...>] [OUTPUT_DIRECTORY <dir>]
#                 [INSTALL_DESTINATION <dir>] [NO_INSTALL])
#  - makes the MODULE target rave_plugin_<name>, file librave_<name>.so, linked against rave::sdk
#    (the C ABI headers, the header-only SDK and Eigen) and <LIBRARIES>;
#  - applies rave_plugin_properties() (hidden visibility, version script, -z defs);
#  - writes it to OUTPUT_DIRECTORY (default: ${CMAKE_CURRENT_BINARY_DIR}/plugins, a folder to
#    put on RAVE_PLUGIN_PATH);
#  - installs it to INSTALL_DESTINATION (default: ${CMAKE_INSTALL_LIBDIR}/rave/plugins, the folder
#    that a rave installed under the same prefix searches by itself) unless NO_INSTALL.
include("${CMAKE_CURRENT_LIST_DIR}/RavePluginProperties.cmake")
include(GNUInstallDirs)

function(rave_add_plugin name)
  cmake_parse_arguments(ARG "NO_INSTALL" "OUTPUT_DIRECTORY;INSTALL_DESTINATION" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "rave_add_plugin(${name}): SOURCES is required")
  endif()
  if(NOT name MATCHES "^[a-z0-9_]+$")
    message(FATAL_ERROR "rave_add_plugin(${name}): the name must be [a-z0-9_]+ like a plugin id")
  endif()
  if(NOT ARG_OUTPUT_DIRECTORY)
    set(ARG_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/plugins")
  endif()
  if(NOT ARG_INSTALL_DESTINATION)
    set(ARG_INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/rave/plugins")
  endif()
  set(target rave_plugin_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE rave::sdk ${ARG_LIBRARIES})
  target_compile_features(${target} PRIVATE cxx_std_20)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  endif()
  rave_plugin_properties(${target})
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME "rave_${name}"
    LIBRARY_OUTPUT_DIRECTORY "${ARG_OUTPUT_DIRECTORY}")
  if(NOT ARG_NO_INSTALL)
    install(TARGETS ${target} LIBRARY DESTINATION "${ARG_INSTALL_DESTINATION}")
  endif()
endfunction()
