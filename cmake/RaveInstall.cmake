# What `cmake --install` puts under the prefix, so that a plugin can be written outside this tree
# (plugins/template shows how) and the installed rave finds it:
#   bin/rave                              the tool (installed in core/CMakeLists.txt)
#   lib/rave/plugins/librave_*.so         the in-tree plugins (installed by rave_add_plugin)
#   include/rave/**                       the C ABI, the SDK and the host headers
#   lib/librave_{plugin_client,conformance,synthetic}.a
#                                         the host's ABI client, the conformance suite (with its
#                                         gtest adapter, rave/conformance/gtest.hpp) and the
#                                         synthetic scans it uses, for a plugin author's tests
#   lib/cmake/rave/                       the package: raveConfig.cmake, its version file, the
#                                         exported rave::abi / rave::sdk / rave::plugin_client /
#                                         rave::conformance targets, rave_add_plugin() and
#                                         plugin.map
include(CMakePackageConfigHelpers)

set(RAVE_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/rave")

install(DIRECTORY "${PROJECT_SOURCE_DIR}/core/include/rave" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")

set_target_properties(rave_synthetic PROPERTIES EXPORT_NAME synthetic)
install(TARGETS rave_abi rave_sdk rave_synthetic rave_plugin_client rave_toml rave_conformance
        EXPORT raveTargets ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}")
install(EXPORT raveTargets NAMESPACE rave:: DESTINATION "${RAVE_INSTALL_CMAKEDIR}")

# The ABI version is read from the header, the one place it is defined.
file(STRINGS "${PROJECT_SOURCE_DIR}/core/include/rave/version.h" _rave_abi_lines
     REGEX "^#define RAVE_ABI_VERSION_(MAJOR|MINOR) [0-9]+")
foreach(line IN LISTS _rave_abi_lines)
  if(line MATCHES "^#define RAVE_ABI_VERSION_(MAJOR|MINOR) ([0-9]+)")
    set(RAVE_ABI_VERSION_${CMAKE_MATCH_1} ${CMAKE_MATCH_2})
  endif()
endforeach()

configure_package_config_file(
  "${PROJECT_SOURCE_DIR}/cmake/raveConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/raveConfig.cmake"
  INSTALL_DESTINATION "${RAVE_INSTALL_CMAKEDIR}"
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_BINDIR RAVE_INSTALL_PLUGIN_DIR)
# The package version is rave's; plugins care about the ABI major, which changes only with
# rave's major (0.x: any minor change may break, hence SameMinorVersion until 1.0).
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(_rave_compatibility SameMinorVersion)
else()
  set(_rave_compatibility SameMajorVersion)
endif()
write_basic_package_version_file("${PROJECT_BINARY_DIR}/raveConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}" COMPATIBILITY ${_rave_compatibility})

install(FILES
  "${PROJECT_BINARY_DIR}/raveConfig.cmake"
  "${PROJECT_BINARY_DIR}/raveConfigVersion.cmake"
  "${PROJECT_SOURCE_DIR}/cmake/RaveAddPlugin.cmake"
  "${PROJECT_SOURCE_DIR}/cmake/RavePluginProperties.cmake"
  "${PROJECT_SOURCE_DIR}/cmake/plugin.map"
  DESTINATION "${RAVE_INSTALL_CMAKEDIR}")
