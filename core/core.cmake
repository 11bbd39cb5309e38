# The host library: I/O, configuration, plugin loading, the pipeline stages and scoring.
add_library(rave_core STATIC
  src/config/config.cpp
  src/eval/eval.cpp
  src/io/atomic_file.cpp
  src/io/csv.cpp
  src/io/estimates_csv.cpp
  src/io/scan_source.cpp
  src/io/scans_csv.cpp
  src/pipeline/feasibility_filter.cpp
  src/pipeline/gate.cpp
  src/pipeline/pipeline.cpp
  src/pipeline/zero_velocity.cpp
  src/plugins/loader.cpp)
add_library(rave::core ALIAS rave_core)
target_link_libraries(rave_core PUBLIC rave::sdk tomlplusplus::tomlplusplus ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_features(rave_core PUBLIC cxx_std_20)
target_compile_definitions(rave_core PRIVATE RAVE_BUILD_PLUGIN_DIR="${RAVE_BUILD_PLUGIN_DIR}")
rave_set_warnings(rave_core)

# The command-line tool.
add_executable(rave cli/main.cpp cli/estimate.cpp cli/eval.cpp cli/plugins.cpp cli/plugin_check.cpp)
target_link_libraries(rave PRIVATE rave::core rave::synthetic)
rave_set_warnings(rave)
set_target_properties(rave PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
install(TARGETS rave RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
