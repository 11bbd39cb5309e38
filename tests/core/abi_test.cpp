// The ABI headers compile as C++20 with -pedantic -Werror here, and as C11 in abi_layout.c; both
// must agree on every layout, or a C plugin and a C++ host would disagree silently.
#include <gtest/gtest.h>

#include <cstddef>

#include "rave/plugin.h"

extern "C" {
size_t rave_c_sizeof_detections(void);
size_t rave_c_sizeof_rejector_input(void);
size_t rave_c_offsetof_rejector_input_seed(void);
size_t rave_c_sizeof_solver_output(void);
size_t rave_c_sizeof_descriptor(void);
size_t rave_c_offsetof_descriptor_create(void);
size_t rave_c_sizeof_instance(void);
size_t rave_c_sizeof_library(void);
size_t rave_c_sizeof_config_entry(void);
}

TEST(Abi, CAndCppAgreeOnLayouts) {
  EXPECT_EQ(rave_c_sizeof_detections(), sizeof(rave_detections));
  EXPECT_EQ(rave_c_sizeof_rejector_input(), sizeof(rave_rejector_input));
  EXPECT_EQ(rave_c_offsetof_rejector_input_seed(), offsetof(rave_rejector_input, seed));
  EXPECT_EQ(rave_c_sizeof_solver_output(), sizeof(rave_solver_output));
  EXPECT_EQ(rave_c_sizeof_descriptor(), sizeof(rave_plugin_descriptor));
  EXPECT_EQ(rave_c_offsetof_descriptor_create(), offsetof(rave_plugin_descriptor, create));
  EXPECT_EQ(rave_c_sizeof_instance(), sizeof(rave_plugin_instance));
  EXPECT_EQ(rave_c_sizeof_library(), sizeof(rave_library));
  EXPECT_EQ(rave_c_sizeof_config_entry(), sizeof(rave_config_entry));
}

TEST(Abi, VersionComesFirstInTheLibraryTable) {
  // The loader reads the version before anything else; it must never move.
  EXPECT_EQ(offsetof(rave_library, abi_version), 0u);
  EXPECT_EQ(sizeof(rave_version), 3 * sizeof(uint32_t));
}

TEST(Abi, HasFieldMacroChecksStructSize) {
  rave_rejector_stats stats{};
  stats.struct_size = offsetof(rave_rejector_stats, termination);
  EXPECT_TRUE(RAVE_STRUCT_HAS_FIELD(&stats, rave_rejector_stats, degenerate_samples));
  EXPECT_FALSE(RAVE_STRUCT_HAS_FIELD(&stats, rave_rejector_stats, termination));
  EXPECT_FALSE(RAVE_STRUCT_HAS_FIELD(&stats, rave_rejector_stats, score));
}
