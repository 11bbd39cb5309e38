// The gtest adapter (rave/conformance/gtest.hpp) as a plugin author uses it, here on the built
// ls library: every check becomes a test (LsConformance.ls_accuracy, ...), and each must pass.
#include "rave/conformance/gtest.hpp"

RAVE_CONFORMANCE_TESTS(LsConformance, RAVE_LS_LIBRARY);

namespace {

// The adapter registered the 4 library checks and the 13 plugin checks of the one plugin.
TEST(ConformanceAdapter, RegistersOneTestPerCheck) {
  const ::testing::UnitTest& unit = *::testing::UnitTest::GetInstance();
  int registered = 0;
  for (int i = 0; i < unit.total_test_suite_count(); ++i) {
    const ::testing::TestSuite& suite = *unit.GetTestSuite(i);
    if (std::string(suite.name()) == "LsConformance") registered = suite.total_test_count();
  }
  EXPECT_EQ(registered, 4 + static_cast<int>(rave::conformance::plugin_check_names().size()));
}

}  // namespace
