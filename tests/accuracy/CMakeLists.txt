# Regression accuracy suite: `ctest -L accuracy`. Baseline: baseline.csv, changed only by
# tools/update_accuracy_baseline.sh (review its diff).
rave_add_test(accuracy_test SOURCES accuracy_test.cpp LIBRARIES rave::core LABELS accuracy)
# Issue 10's targets on the hard synthetic scenarios (configs/tracking.toml against the oracle).
rave_add_test(hard_scenarios_test SOURCES hard_scenarios_test.cpp LIBRARIES rave::core
              LABELS accuracy)
target_compile_definitions(hard_scenarios_test PRIVATE
                           RAVE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
