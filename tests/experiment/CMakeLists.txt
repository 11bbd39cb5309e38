# The experiment library (core/src/experiment/): schema, run_sequence, runner, reports.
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
  target_compile_options(rave_experiment_broken_${name} PRIVATE ${RAVE_TEST_COMPILE_OPTIONS})
  set_target_properties(rave_experiment_broken_${name} PROPERTIES
    OUTPUT_NAME "rave_broken_${name}" LIBRARY_OUTPUT_DIRECTORY "${rave_experiment_broken_dir}")
endforeach()

rave_add_test(experiment_test
  SOURCES schema_test.cpp reports_test.cpp run_sequence_test.cpp runner_test.cpp odometry_test.cpp
          cell_store_test.cpp isolated_cells_test.cpp execute_test.cpp experiment_shards_test.cpp
  LIBRARIES rave::core rave_test_dataset_files)
target_compile_definitions(experiment_test PRIVATE RAVE_EXECUTABLE="$<TARGET_FILE:rave>"
                           RAVE_BROKEN_PLUGIN_DIR="${rave_experiment_broken_dir}")
add_dependencies(experiment_test rave rave_plugin_ransac rave_plugin_ls
                 rave_experiment_broken_segfaults rave_experiment_broken_aborts
                 rave_experiment_broken_loops)
