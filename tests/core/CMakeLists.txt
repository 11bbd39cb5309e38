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

rave_add_test(csv_test SOURCES csv_test.cpp LIBRARIES rave::core)
rave_add_test(config_test SOURCES config_test.cpp LIBRARIES rave::core)
rave_add_test(toml_table_test SOURCES toml_table_test.cpp LIBRARIES rave::core)
rave_add_test(rig_test SOURCES rig_test.cpp LIBRARIES rave::core)
rave_add_test(stages_test SOURCES stages_test.cpp LIBRARIES rave::core)
rave_add_test(eval_test SOURCES eval_test.cpp LIBRARIES rave::core)
rave_add_test(statistics_test SOURCES statistics_test.cpp LIBRARIES rave::core)

set(core_plugins rave_plugin_ransac rave_plugin_ls rave_plugin_none)
rave_add_test(loader_test SOURCES loader_test.cpp LIBRARIES rave::core)
add_dependencies(loader_test ${core_plugins})
rave_add_test(pipeline_test SOURCES pipeline_test.cpp LIBRARIES rave::core rave::synthetic)
# With the precompiled header, GCC 12 at -O3 inlines std::string's copies here differently and
# warns falsely (-Warray-bounds inside char_traits' memcpy); compiled without it, it does not.
set_target_properties(pipeline_test PROPERTIES DISABLE_PRECOMPILE_HEADERS ON)
add_dependencies(pipeline_test ${core_plugins})
rave_add_test(scan_stream_test SOURCES scan_stream_test.cpp LIBRARIES rave::core)
add_dependencies(scan_stream_test ${core_plugins})
rave_add_test(cli_test SOURCES cli_test.cpp LIBRARIES rave::core)
add_dependencies(cli_test rave ${core_plugins})
target_compile_definitions(cli_test PRIVATE RAVE_BINARY="$<TARGET_FILE:rave>")
rave_add_test(oracle_test SOURCES oracle_test.cpp LIBRARIES rave::core rave::synthetic)
rave_add_test(mode_selection_test SOURCES mode_selection_test.cpp LIBRARIES rave::core)
rave_add_test(noise_model_test SOURCES noise_model_test.cpp LIBRARIES rave::core)
