# Tests of the host: ABI headers, I/O, config, loader, pipeline stages, CLI.

# The ABI headers must compile as plain C11 and as C++20 with -pedantic, warnings as errors.
add_library(rave_abi_as_c OBJECT abi_layout.c)
target_link_libraries(rave_abi_as_c PRIVATE rave::abi)
set_target_properties(rave_abi_as_c PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(rave_abi_as_c PRIVATE -Wall -Wextra -pedantic -Werror)

rave_add_test(abi_test SOURCES abi_test.cpp $<TARGET_OBJECTS:rave_abi_as_c> LIBRARIES rave::abi)
target_compile_options(abi_test PRIVATE -Werror)
# Without the tests' precompiled header: this test is the ABI headers compiling on their own.
set_target_properties(abi_test PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)

# The MSAC search that gives the mode selector's test its modes: the test's workload, so compiled
# with the workloads' options, not the tests' (msac_modes.hpp).
add_library(rave_test_msac_modes STATIC msac_modes.cpp)
target_link_libraries(rave_test_msac_modes PUBLIC rave::core)
target_compile_features(rave_test_msac_modes PUBLIC cxx_std_20)
target_compile_options(rave_test_msac_modes PRIVATE ${RAVE_TEST_WORKLOAD_COMPILE_OPTIONS})
rave_set_warnings(rave_test_msac_modes)

# The other host units in one executable.
set(core_plugins rave_plugin_ransac rave_plugin_ls rave_plugin_none)
rave_add_test(core_test
  SOURCES atomic_file_test.cpp csv_test.cpp config_test.cpp toml_table_test.cpp rig_test.cpp
          stages_test.cpp eval_test.cpp statistics_test.cpp loader_test.cpp scan_stream_test.cpp
          cli_test.cpp oracle_test.cpp mode_selection_test.cpp noise_model_test.cpp
          pipeline_test.cpp
  LIBRARIES rave::core rave::synthetic rave_test_msac_modes)
add_dependencies(core_test rave ${core_plugins})
target_compile_definitions(core_test PRIVATE RAVE_BINARY="$<TARGET_FILE:rave>")

