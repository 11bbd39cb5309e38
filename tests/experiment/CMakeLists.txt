# The experiment library (core/src/experiment/): schema, run_sequence, runner, reports.
rave_add_test(schema_test SOURCES schema_test.cpp LIBRARIES rave::core rave_test_dataset_files)
rave_add_test(reports_test SOURCES reports_test.cpp LIBRARIES rave::core)
rave_add_test(run_sequence_test SOURCES run_sequence_test.cpp LIBRARIES rave::core)
rave_add_test(runner_test SOURCES runner_test.cpp LIBRARIES rave::core)
add_dependencies(run_sequence_test rave_plugin_ransac rave_plugin_ls)
add_dependencies(runner_test rave_plugin_ransac rave_plugin_ls)
