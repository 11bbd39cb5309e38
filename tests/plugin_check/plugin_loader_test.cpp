// The host loader refuses broken plugin libraries with messages that name the library and what
// is wrong (the libraries are built by tests/plugin_check/CMakeLists.txt into a test-only folder).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "rave/loader.hpp"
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

}  // namespace
