# Regression accuracy suite: `ctest -L accuracy`. Baseline: baseline.csv, changed only by
# tools/update_accuracy_baseline.sh (review its diff).
# hard_scenarios_test.cpp: issue 10's targets on the hard synthetic scenarios
# (configs/default.toml against the oracle).
# odometry_targets_test.cpp: issue 14's odometry targets on the recorded rigs (../shared/data;
# skipped without it).
rave_add_test(accuracy_test SOURCES accuracy_test.cpp hard_scenarios_test.cpp
              odometry_targets_test.cpp LIBRARIES rave::core LABELS accuracy)
