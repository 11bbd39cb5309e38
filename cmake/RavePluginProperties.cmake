# rave_plugin_properties(<target>)
# The link rules the plugin ABI (rave/plugin.h) asks of every plugin library, in one place for
# the in-tree plugins and for outside authors (this file is installed with the rave package):
#  - hidden visibility, so that only the entry marked RAVE_PLUGIN_EXPORT is exported;
#  - the version script plugin.map (beside this file), which keeps that one symbol global even
#    if a static dependency was built with default visibility;
#  - -z defs, so that an unresolved symbol fails at link time rather than at dlopen in a user's
#    run;
#  - the file name lib<OUTPUT_NAME>.so that the host's folder scan picks up;
#  - the SDK's compile flags (rave_plugin_compile_options below).
# The target must be a MODULE library (never linked against, only dlopen()ed).
set(_rave_plugin_map "${CMAKE_CURRENT_LIST_DIR}/plugin.map")

# rave_plugin_compile_options(<target>)
# The flags every translation unit of a plugin is compiled with, PRIVATE to that target so that
# they never reach a host that links the SDK: SIMD reductions in the SDK's hot scoring loops
# (`#pragma omp simd` through RAVE_SDK_SIMD, no OpenMP runtime), and -fno-math-errno so that
# std::sqrt in those loops (the unit directions) vectorises too: nothing in rave reads errno, and
# the results are the same IEEE square roots. Also for a plugin's sources built as a library of
# their own (the in-tree plugins' logic, shared by the module and its tests).
function(rave_plugin_compile_options target)
  target_compile_options(${target} PRIVATE -fopenmp-simd -fno-math-errno)
  target_compile_definitions(${target} PRIVATE RAVE_SDK_SIMD=1)
endfunction()

function(rave_plugin_properties target)
  get_target_property(type ${target} TYPE)
  if(NOT type STREQUAL "MODULE_LIBRARY")
    message(FATAL_ERROR "rave: plugin target '${target}' must be add_library(${target} MODULE ...), found ${type}")
  endif()
  set_target_properties(${target} PROPERTIES
    PREFIX "lib"
    C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(${target} PRIVATE
    "-Wl,--version-script=${_rave_plugin_map}" "-Wl,-z,defs")
  set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS "${_rave_plugin_map}")
  rave_plugin_compile_options(${target})
endfunction()
