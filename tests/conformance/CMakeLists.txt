# The conformance suite as a library (rave/conformance/suite.hpp): against deliberately broken
# plugins (the libraries of tests/plugin_check/broken and plugins written into the test) with the
# exact failures asserted, against real plugins, and through the gtest adapter.
set(broken_dir "${PROJECT_BINARY_DIR}/tests/plugin_check/broken")

rave_add_test(conformance_test SOURCES conformance_test.cpp LIBRARIES rave::conformance)
target_compile_definitions(conformance_test PRIVATE RAVE_BROKEN_PLUGIN_DIR="${broken_dir}")
add_dependencies(conformance_test rave_plugin_ls rave_plugin_ransac rave_broken_returns_nan
                 rave_broken_ignores_seed rave_broken_wrong_abi rave_broken_missing_entry)

# The adapter a plugin author uses, on a real library: one gtest per check.
rave_add_test(conformance_gtest_test SOURCES conformance_gtest_test.cpp LIBRARIES rave::conformance)
target_compile_definitions(conformance_gtest_test PRIVATE
  RAVE_LS_LIBRARY="$<TARGET_FILE:rave_plugin_ls>")
add_dependencies(conformance_gtest_test rave_plugin_ls)
