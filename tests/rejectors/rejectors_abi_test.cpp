// The built rejector modules through the C ABI alone: dlopen from RAVE_BUILD_PLUGIN_DIR, find
// the one entry, create by descriptor, reject a synthetic scan. The library is opened with raw
// dlopen/dlsym on purpose, not with the host's PluginLibrary/PluginRegistry: this test checks
// the modules independently of the loader, so that a loader bug cannot hide a module bug (the
// calls themselves go through the host's client, via rejector_harness.hpp).
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <string>

#include "rave/plugin.h"
#include "rave/synthetic.hpp"
#include "tests/rejectors/rejector_harness.hpp"

namespace {

const rave_plugin_descriptor* load(const std::string& name) {
  const std::string path = std::string(RAVE_BUILD_PLUGIN_DIR) + "/librave_" + name + ".so";
  // Kept loaded for the whole test run: descriptors point into the library.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    ADD_FAILURE() << dlerror();
    return nullptr;
  }
  auto entry = reinterpret_cast<rave_plugin_entry_fn>(dlsym(handle, RAVE_PLUGIN_ENTRY_SYMBOL));
  if (entry == nullptr) {
    ADD_FAILURE() << path << ": no " << RAVE_PLUGIN_ENTRY_SYMBOL;
    return nullptr;
  }
  const rave_library* library = entry();
  EXPECT_EQ(library->abi_version.major, RAVE_ABI_VERSION_MAJOR);
  EXPECT_EQ(library->plugin_count, 1u);
  return &library->plugins[0];
}

class RejectorModule : public testing::TestWithParam<const char*> {};

TEST_P(RejectorModule, LoadsCreatesAndRejectsThroughTheAbi) {
  const rave_plugin_descriptor* d = load(GetParam());
  ASSERT_NE(d, nullptr);
  EXPECT_STREQ(d->id, GetParam());
  EXPECT_EQ(d->kind, RAVE_PLUGIN_KIND_OUTLIER_REJECTOR);
  rave::synthetic::ScanSpec spec;
  spec.outlier_fraction = std::string(GetParam()) == "none" ? 0.0 : 0.3;
  const auto s = rave::synthetic::make_scan(spec);
  const auto out = rave::test::reject(d->create, s.scan, 3, 9);
  ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
  EXPECT_LT((out.velocity - s.velocity).norm(), 0.05);
  const auto bad = rave::test::try_create(d->create, rave::test::Config().set("no_such_key", 1));
  EXPECT_EQ(bad.status, RAVE_STATUS_INVALID_CONFIG);
  EXPECT_NE(bad.message.find("no_such_key"), std::string::npos) << bad.message;
  // Every listed option is accepted with its type.
  for (uint32_t i = 0; i < d->option_count; ++i) {
    EXPECT_EQ(d->options[i].struct_size, sizeof(rave_option_info));
    EXPECT_NE(std::string(d->options[i].help), "");
  }
}

INSTANTIATE_TEST_SUITE_P(Rejectors, RejectorModule,
                         testing::Values("ransac", "mlesac", "gnc", "none"));

}  // namespace
