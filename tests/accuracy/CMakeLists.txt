# Regression accuracy suite: `ctest -L accuracy`. Baseline: baseline.csv, changed only by
# tools/update_accuracy_baseline.sh (review its diff).
rave_add_test(accuracy_test SOURCES accuracy_test.cpp LIBRARIES rave::core LABELS accuracy)
