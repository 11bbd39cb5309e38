// rave/conformance/gtest.hpp - the conformance suite (rave/conformance/suite.hpp) as GoogleTest
// tests, for a plugin author's own test executable: one test per library check and per plugin x
// check, each failing with the suite's message.
//
//   #include "rave/conformance/gtest.hpp"
//   RAVE_CONFORMANCE_TESTS(Lmeds, LMEDS_LIBRARY_PATH)   // at namespace scope
//
// or, for a plugin whose descriptor is linked into the test (no library file):
//
//   rave::conformance::register_plugin_tests("Lmeds", descriptor);   // before RUN_ALL_TESTS
//
// Link the test with rave::conformance and GTest::gtest_main (find_package(rave) provides the
// former; plugins/template/CMakeLists.txt shows it). The tests are registered at start-up, so
// `--gtest_list_tests` and ctest's gtest_discover_tests see every one. Header-only: rave's own
// libraries do not depend on GoogleTest.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "rave/conformance/suite.hpp"

namespace rave::conformance {

namespace detail {

class ConformanceTest : public ::testing::Test {
 public:
  explicit ConformanceTest(std::function<CheckResult()> check) : check_(std::move(check)) {}
  void TestBody() override {
    const CheckResult result = check_();
    if (result.pass) {
      RecordProperty("detail", result.detail);
    } else {
      ADD_FAILURE() << "conformance check '" << result.name << "' failed: " << result.detail;
    }
  }

 private:
  std::function<CheckResult()> check_;
};

// gtest names: "create-destroy" -> "create_destroy", "lmeds: accuracy" -> "lmeds_accuracy".
inline std::string test_name(const std::string& check_name) {
  std::string out;
  for (char c : check_name) {
    if (c == ' ') continue;
    out += (c == '-' || c == ':') ? '_' : c;
  }
  return out;
}

inline void register_test(const std::string& suite, const std::string& name,
                          std::function<CheckResult()> check) {
  ::testing::RegisterTest(suite.c_str(), test_name(name).c_str(), nullptr, nullptr, __FILE__,
                          __LINE__,
                          [check]() -> ::testing::Test* { return new ConformanceTest(check); });
}

}  // namespace detail

// One test per plugin check of `plugin`, in the suite `suite`. The descriptor must outlive the
// test run.
inline void register_plugin_tests(const std::string& suite, const rave_plugin_descriptor& plugin,
                                  const Options& options = {}) {
  for (const std::string& check : plugin_check_names()) {
    detail::register_test(suite, std::string(plugin.id) + "_" + check, [&plugin, check, options] {
      return run_plugin_check(plugin, check, options);
    });
  }
}

// The library checks run now (they decide which plugins there are); each becomes a test that
// reports its result, then every plugin of the library gets its tests.
inline void register_library_tests(const std::string& suite, const std::filesystem::path& library,
                                   const Options& options = {}) {
  const CheckedLibrary checked = check_library_table(library, options);
  for (const CheckResult& result : checked.results) {
    detail::register_test(suite, result.name, [result] { return result; });
  }
  for (const rave_plugin_descriptor* plugin : checked.plugins) {
    register_plugin_tests(suite, *plugin, options);
  }
}

}  // namespace rave::conformance

// Registers the conformance tests of the plugin library at PATH under the gtest suite SUITE.
#define RAVE_CONFORMANCE_TESTS(SUITE, PATH)                    \
  static const bool rave_conformance_registered_##SUITE = [] { \
    ::rave::conformance::register_library_tests(#SUITE, PATH); \
    return true;                                               \
  }()
