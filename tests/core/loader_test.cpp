// Loader failures, each with its own message naming the library. (The wrong-major and
// missing-symbol libraries are exercised with the broken test plugins in tests/plugin_check.)
#include "rave/loader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "rave/config.hpp"
#include "tests/harness/file_bytes.hpp"
#include "tests/harness/input_error.hpp"

using ::testing::HasSubstr;

namespace {

const std::filesystem::path kPlugins = RAVE_BUILD_PLUGIN_DIR;

std::filesystem::path scratch_dir(const std::string& name) {
  return rave::test::fresh_folder("loader_" + name);
}

template <class F>
std::string loader_error(F&& f) {
  return rave::test::input_error_of([&] { f(); });
}

}  // namespace

TEST(Loader, LoadsTheBuiltPluginsById) {
  rave::PluginRegistry registry;
  registry.load_path({kPlugins});
  const rave::PluginInfo& ransac = registry.find("ransac", RAVE_PLUGIN_KIND_OUTLIER_REJECTOR);
  EXPECT_EQ(ransac.abi_version.major, static_cast<uint32_t>(RAVE_ABI_VERSION_MAJOR));
  EXPECT_EQ(ransac.library.filename(), "librave_ransac.so");
  EXPECT_NO_THROW(registry.find("ls", RAVE_PLUGIN_KIND_SOLVER));
}

TEST(Loader, MissingFile) {
  rave::PluginRegistry registry;
  EXPECT_THAT(loader_error([&] { registry.load_library("/nonexistent/libx.so"); }),
              HasSubstr("/nonexistent/libx.so: plugin library not found"));
  EXPECT_THAT(loader_error([&] { registry.load_path({"/nonexistent/dir"}); }),
              HasSubstr("/nonexistent/dir: plugin path entry does not exist"));
}

TEST(Loader, NotASharedLibrary) {
  const auto dir = scratch_dir("not_so");
  std::ofstream(dir / "libfake.so") << "this is text, not ELF";
  rave::PluginRegistry registry;
  EXPECT_THAT(loader_error([&] { registry.load_path({dir}); }),
              HasSubstr("libfake.so: not a loadable shared library"));
}

TEST(Loader, DuplicateIdNamesBothLibraries) {
  const auto dir = scratch_dir("duplicate");
  std::filesystem::copy_file(kPlugins / "librave_ls.so", dir / "librave_ls_copy.so");
  rave::PluginRegistry registry;
  registry.load_library(kPlugins / "librave_ls.so");
  const std::string e = loader_error([&] { registry.load_library(dir / "librave_ls_copy.so"); });
  EXPECT_THAT(e, HasSubstr("librave_ls_copy.so: duplicate plugin id 'ls', already provided by"));
  EXPECT_THAT(e, HasSubstr("librave_ls.so"));
}

TEST(Loader, SameLibraryTwiceIsLoadedOnce) {
  rave::PluginRegistry registry;
  registry.load_path({kPlugins, kPlugins});
  int ls = 0;
  for (const auto& p : registry.plugins()) ls += std::string(p.descriptor->id) == "ls";
  EXPECT_EQ(ls, 1);
}

TEST(Loader, UnknownIdListsWhatIsAvailable) {
  rave::PluginRegistry registry;
  registry.load_path({kPlugins});
  const std::string e =
      loader_error([&] { registry.find("ransack", RAVE_PLUGIN_KIND_OUTLIER_REJECTOR); });
  EXPECT_THAT(e, HasSubstr("unknown rejector plugin 'ransack'; available:"));
  EXPECT_THAT(e, HasSubstr("ransac"));
  EXPECT_THAT(loader_error([&] { registry.find("ls", RAVE_PLUGIN_KIND_OUTLIER_REJECTOR); }),
              HasSubstr("is a solver, expected a rejector"));
}

TEST(Loader, BadPluginOptionNamesConfigFileAndLine) {
  rave::PluginRegistry registry;
  registry.load_path({kPlugins});
  const rave::Config config = rave::parse_config(
      "[rejector]\nplugin = \"ransac\"\ninlier_threshold = -1.0\n[solver]\nplugin = \"ls\"\n"
      "colour = \"red\"\n",
      "my.toml");
  const std::string bad_value = loader_error([&] {
    rave::PluginInstance(registry, config.pipeline.rejector, RAVE_PLUGIN_KIND_OUTLIER_REJECTOR,
                         config.file);
  });
  EXPECT_THAT(bad_value, HasSubstr("my.toml:3: [rejector] plugin 'ransac'"));
  EXPECT_THAT(bad_value, HasSubstr("inlier_threshold"));
  const std::string unknown = loader_error([&] {
    rave::PluginInstance(registry, config.pipeline.solver, RAVE_PLUGIN_KIND_SOLVER, config.file);
  });
  EXPECT_THAT(unknown, HasSubstr("my.toml:6: [solver] plugin 'ls'"));
  EXPECT_THAT(unknown, HasSubstr("unknown key 'colour'"));
}

TEST(Loader, SearchPathPutsConfigFirstThenEnvironment) {
  setenv("RAVE_PLUGIN_PATH", "/env/a:/env/b", 1);
  rave::Config config;
  config.plugin_path = {"/from/config"};
  const auto path = rave::PluginRegistry::search_path(&config);
  unsetenv("RAVE_PLUGIN_PATH");
  ASSERT_GE(path.size(), 4u);
  EXPECT_EQ(path[0], "/from/config");
  EXPECT_EQ(path[1], "/env/a");
  EXPECT_EQ(path[2], "/env/b");
}
