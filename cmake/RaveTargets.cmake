# Helpers shared by the core, the plugins and the tests.
include("${CMAKE_CURRENT_LIST_DIR}/RavePluginProperties.cmake")

# Warnings for our own targets only (never global flags).
# -Wno-restrict: GCC 12 warns falsely on `"literal" + std::string` at -O2 and above
# (GCC bug 105329, fixed in GCC 13); the warning has no true positive in this code base.
function(rave_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)
endfunction()

# rave_unity_build(<target> [BATCH_SIZE <n>])
# Compiles the target's sources in batches of <n> (default 8; 0: all of them in one batch) when
# RAVE_UNITY_BUILD is ON (the top-level CMakeLists.txt). A batch is one translation unit, so the
# sources of one target must not define the same file-local name twice: a helper that two files
# both need lives in a header, and file-local names say what they are (kExperimentUsage, not
# kUsage). 8 keeps a batch's memory and time moderate and leaves the two cores several batches
# of rave_core to share.
function(rave_unity_build target)
  cmake_parse_arguments(ARG "" "BATCH_SIZE" "" ${ARGN})
  if(NOT DEFINED ARG_BATCH_SIZE)
    set(ARG_BATCH_SIZE 8)
  endif()
  set_target_properties(${target} PROPERTIES UNITY_BUILD ${RAVE_UNITY_BUILD}
                        UNITY_BUILD_BATCH_SIZE ${ARG_BATCH_SIZE} UNITY_BUILD_MODE BATCH)
endfunction()

# rave_add_plugin(<name> SOURCES <files...> [LOGIC <files...>] [LIBRARIES <targets...>])
# Builds a plugin library the way the ABI requires: a MODULE (never linked against), hidden
# visibility with one exported symbol enforced by a version script, and -z defs so that an
# unresolved symbol fails at link time rather than at dlopen in a user's run.
# LOGIC: the sources a test also calls directly (the estimator, not the entry point). They are
# compiled once, into the static library rave_plugin_<name>_logic (alias rave::plugin_<name>),
# with exactly the module's flags, and linked into the module and into the tests.
function(rave_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LOGIC;LIBRARIES" ${ARGN})
  set(target rave_plugin_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE rave::sdk ${ARG_LIBRARIES})
  target_compile_features(${target} PRIVATE cxx_std_20)
  rave_set_warnings(${target})
  # The visibility, version script and -z defs rules, shared with outside plugins (installed).
  rave_plugin_properties(${target})
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME "rave_${name}"
    LIBRARY_OUTPUT_DIRECTORY "${RAVE_BUILD_PLUGIN_DIR}")
  if(ARG_LOGIC)
    set(logic rave_plugin_${name}_logic)
    add_library(${logic} STATIC ${ARG_LOGIC})
    add_library(rave::plugin_${name} ALIAS ${logic})
    # The sources include "plugins/<name>/<file>.hpp", the path the tests use too.
    target_include_directories(${logic} PUBLIC "${PROJECT_SOURCE_DIR}")
    target_link_libraries(${logic} PUBLIC rave::sdk ${ARG_LIBRARIES})
    target_compile_features(${logic} PUBLIC cxx_std_20)
    rave_set_warnings(${logic})
    rave_plugin_compile_options(${logic})
    set_target_properties(${logic} PROPERTIES POSITION_INDEPENDENT_CODE ON
      C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
    target_link_libraries(${target} PRIVATE ${logic})
  endif()
  install(TARGETS ${target} LIBRARY DESTINATION "${RAVE_INSTALL_PLUGIN_DIR}")
  set_property(GLOBAL APPEND PROPERTY RAVE_PLUGIN_TARGETS ${target})
endfunction()
