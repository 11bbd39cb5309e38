# The experiment library (core/src/experiment/): schema, run_sequence, runner, reports.
rave_add_test(schema_test SOURCES schema_test.cpp LIBRARIES rave::core rave_test_dataset_files)
rave_add_test(reports_test SOURCES reports_test.cpp LIBRARIES rave::core)
rave_add_test(run_sequence_test SOURCES run_sequence_test.cpp LIBRARIES rave::core)
rave_add_test(runner_test SOURCES runner_test.cpp LIBRARIES rave::core)
add_dependencies(run_sequence_test rave_plugin_ransac rave_plugin_ls)
add_dependencies(runner_test rave_plugin_ransac rave_plugin_ls)

# Sharding, resume, merge and crash isolation (rave/experiment/{shard,cell_store,fingerprint,
# isolated_cells,execute,merge}.hpp). The broken plugins (a segfault, an abort, an endless loop)
# are built into a test-only folder, outside the build's plugin folder, so no other pipeline
# loads them and an experiment that does runs their cells isolated.
set(rave_experiment_broken_dir "${CMAKE_CURRENT_BINARY_DIR}/broken")
foreach(name segfaults aborts loops)
  add_library(rave_experiment_broken_${name} MODULE broken/${name}.cpp)
  target_link_libraries(rave_experiment_broken_${name} PRIVATE rave::sdk)
  target_compile_features(rave_experiment_broken_${name} PRIVATE cxx_std_20)
  rave_set_warnings(rave_experiment_broken_${name})
  rave_plugin_properties(rave_experiment_broken_${name})
  set_target_properties(rave_experiment_broken_${name} PROPERTIES
    OUTPUT_NAME "rave_broken_${name}" LIBRARY_OUTPUT_DIRECTORY "${rave_experiment_broken_dir}")
endforeach()

rave_add_test(cell_store_test SOURCES cell_store_test.cpp LIBRARIES rave::core)
rave_add_test(isolated_cells_test SOURCES isolated_cells_test.cpp LIBRARIES rave::core)
rave_add_test(execute_test SOURCES execute_test.cpp LIBRARIES rave::core)
target_compile_definitions(execute_test PRIVATE
                           RAVE_BROKEN_PLUGIN_DIR="${rave_experiment_broken_dir}")
add_dependencies(execute_test rave_plugin_ransac rave_plugin_ls rave_experiment_broken_segfaults
                 rave_experiment_broken_aborts rave_experiment_broken_loops)
rave_add_test(experiment_shards_test SOURCES experiment_shards_test.cpp LIBRARIES rave::core)
target_compile_definitions(experiment_shards_test PRIVATE RAVE_EXECUTABLE="$<TARGET_FILE:rave>")
add_dependencies(experiment_shards_test rave rave_plugin_ransac rave_plugin_ls)
