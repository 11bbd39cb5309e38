// The host loader refuses broken plugin libraries with messages that name the library and what
// is wrong (the libraries are built by tests/plugin_check/CMakeLists.txt into a test-only folder).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "rave/loader.hpp"
#include "rave/plugins/client.hpp"
#include "rave/plugins/linear_model.hpp"
#include "rave/version.h"

namespace {

using ::testing::HasSubstr;

std::filesystem::path broken(const std::string& name) {
  return std::filesystem::path(RAVE_BROKEN_PLUGIN_DIR) / ("librave_broken_" + name + ".so");
}

std::string load_error(const std::filesystem::path& library) {
  rave::PluginRegistry registry;
  try {
    registry.load_library(library);
  } catch (const rave::PluginError& e) {
    EXPECT_TRUE(registry.plugins().empty());
    return e.what();
  }
  ADD_FAILURE() << library << " was loaded";
  return {};
}

TEST(PluginLoader, RefusesAnotherAbiMajorNamingBothVersions) {
  const std::string message = load_error(broken("wrong_abi"));
  EXPECT_THAT(message, HasSubstr("librave_broken_wrong_abi.so"));
  EXPECT_THAT(message, HasSubstr("built for rave plugin ABI " +
                                 std::to_string(RAVE_ABI_VERSION_MAJOR + 1) + ".0.0"));
  EXPECT_THAT(message, HasSubstr("this rave uses ABI " + std::to_string(RAVE_ABI_VERSION_MAJOR) +
                                 "." + std::to_string(RAVE_ABI_VERSION_MINOR)));
}

TEST(PluginLoader, RefusesALibraryWithoutTheEntrySymbol) {
  const std::string message = load_error(broken("missing_entry"));
  EXPECT_THAT(message, HasSubstr("librave_broken_missing_entry.so"));
  EXPECT_THAT(message, HasSubstr("no entry symbol 'rave_plugin_entry'"));
}

TEST(PluginLoader, RefusesAFileThatIsNotALibrary) {
  const std::string message = load_error(std::filesystem::path(RAVE_SOURCE_DIR) / "CMakeLists.txt");
  EXPECT_THAT(message, HasSubstr("not a loadable shared library"));
}

TEST(PluginLoader, LoadsAWellFormedLibraryEvenIfItsPluginMisbehaves) {
  // returns_nan is ABI-conformant on paper: the loader accepts it; plugin-check and the
  // pipeline's output checks are what catch it.
  rave::PluginRegistry registry;
  registry.load_library(broken("returns_nan"));
  ASSERT_EQ(registry.plugins().size(), 1u);
  EXPECT_STREQ(registry.plugins()[0].descriptor->id, "broken_nan");
  EXPECT_EQ(registry.find("broken_nan", RAVE_PLUGIN_KIND_SOLVER).abi_version.major,
            static_cast<uint32_t>(RAVE_ABI_VERSION_MAJOR));
}

// A library built for ABI 1.0: its descriptors are shorter (no `capabilities`), so the loader
// must step through them at their own stride; the client reads its capabilities as 0 and refuses
// it a linear model with a message naming the plugin and the capability.
TEST(PluginLoader, LoadsAnAbi10LibraryAndRefusesItAModel) {
  rave::PluginRegistry registry;
  registry.load_library(std::filesystem::path(RAVE_BROKEN_PLUGIN_DIR) / "librave_abi_1_0.so");
  ASSERT_EQ(registry.plugins().size(), 2u);
  const rave::PluginInfo& solver = registry.find("abi_1_0_ls", RAVE_PLUGIN_KIND_SOLVER);
  EXPECT_EQ(solver.abi_version.minor, 0u);
  EXPECT_EQ(rave::descriptor_capabilities(*solver.descriptor), 0u);
  const rave::PluginInfo& rejector =
      registry.find("abi_1_0_all", RAVE_PLUGIN_KIND_OUTLIER_REJECTOR);

  rave::Scan scan;
  for (int i = 0; i < 10; ++i) {
    const double a = 0.1 * i;
    scan.x.push_back(10 * std::cos(a));
    scan.y.push_back(10 * std::sin(a));
    scan.z.push_back(0.0);
    scan.doppler.push_back(-(2.0 * std::cos(a) - 0.5 * std::sin(a)));
  }
  rave::PluginInstance reject(*rejector.descriptor);
  rave::RejectRequest request;
  request.scan = &scan;
  request.dimensions = 2;
  request.max_hypotheses = 3;
  const rave::RejectResult plain = reject.reject(request);
  ASSERT_TRUE(plain.ok()) << plain.error;
  EXPECT_NEAR(plain.velocity.x(), 2.0, 1e-12);
  ASSERT_EQ(plain.hypotheses.size(), 1u);  // made by the client from the 1.0 fields
  EXPECT_EQ(plain.hypotheses[0].inliers, 10u);

  const rave::LinearModel model = rave::doppler_model(scan, 2);
  const rave::LinearModelView view = model.view();
  request.model = &view;
  try {
    reject.reject(request);
    ADD_FAILURE() << "a 1.0 plugin was handed a linear model";
  } catch (const rave::PluginError& e) {
    EXPECT_THAT(e.what(), HasSubstr("plugin 'abi_1_0_all'"));
    EXPECT_THAT(e.what(), HasSubstr("RAVE_CAPABILITY_LINEAR_MODEL"));
  }
  rave::PluginInstance solve(*solver.descriptor);
  rave::SolveRequest solve_request;
  solve_request.scan = &scan;
  solve_request.dimensions = 2;
  solve_request.model = &view;
  EXPECT_THROW(solve.solve(solve_request), rave::PluginError);
}

}  // namespace
