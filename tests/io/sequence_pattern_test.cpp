#include "rave/io/sequence_pattern.hpp"

#include <gtest/gtest.h>

#include "dataset_files.hpp"
#include "rave/error.hpp"

namespace rave::test {
namespace {

TEST(SequencePattern, NaturalOrderComparesDigitRunsByValue) {
  EXPECT_TRUE(io::natural_less("sequence_2", "sequence_10"));
  EXPECT_FALSE(io::natural_less("sequence_10", "sequence_2"));
  EXPECT_TRUE(io::natural_less("scene-0061", "scene-0103"));
  EXPECT_TRUE(io::natural_less("a", "a1"));
  EXPECT_FALSE(io::natural_less("a1", "a1"));
}

void write_minimal_sequence(const fs::path& dir) {
  RadarScenesFiles f;
  f.sensors = {{1, 3.6, -0.8, -1.4}, {2, 3.8, -0.7, -0.4}, {3, 3.8, 0.7, 0.4}};
  f.odometry = {{0, 0, 0, 0, 1, 0}};
  write_radarscenes(f, dir);
}

TEST(SequencePattern, EveryRadarScenesSequenceAndRadarInAStableOrder) {
  const fs::path root = fresh_folder("pattern_rs");
  for (const char* name : {"sequence_10", "sequence_2", "sequence_1"})
    write_minimal_sequence(root / name);
  fs::create_directories(root / "sequence_3");  // no radar_data.h5: not a sequence
  const auto all =
      io::expand_sequence_pattern("radarscenes:" + (root / "sequence_*").string() + ":radar[13]");
  ASSERT_EQ(all.size(), 6u);
  EXPECT_EQ(all[0].name, "sequence_1/radar1");
  EXPECT_EQ(all[1].name, "sequence_1/radar3");
  EXPECT_EQ(all[2].name, "sequence_2/radar1");
  EXPECT_EQ(all[5].name, "sequence_10/radar3");
  EXPECT_EQ(all[5].source, "radarscenes:" + (root / "sequence_10").string() + ":radar3");
  const auto rigs = io::expand_sequence_pattern("radarscenes:" + (root / "sequence_*").string());
  ASSERT_EQ(rigs.size(), 3u);
  EXPECT_EQ(rigs[2].source, "radarscenes:" + (root / "sequence_10").string());
  EXPECT_THROW(io::expand_sequence_pattern("radarscenes:" + (root / "nothing_*").string()),
               InputError);
  fs::remove_all(root);
}

TEST(SequencePattern, EveryNuScenesSceneAndChannel) {
  const fs::path root = fresh_folder("pattern_ns");
  NuScenesFiles f;
  f.scene = "scene-0061";
  write_nuscenes(f, root);  // the writer adds a second scene, scene-9999
  const auto all =
      io::expand_sequence_pattern("nuscenes:" + root.string() + ":scene-*:RADAR_BACK_*");
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].name, "scene-0061/rear_left");
  EXPECT_EQ(all[0].source, "nuscenes:" + root.string() + ":scene-0061:RADAR_BACK_LEFT");
  EXPECT_EQ(all[3].name, "scene-9999/rear_right");
  const auto fronts = io::expand_sequence_pattern("nuscenes:" + root.string() + ":scene-00*:front");
  ASSERT_EQ(fronts.size(), 1u);
  EXPECT_EQ(io::expand_sequence_pattern("nuscenes:" + root.string() + ":*").size(), 2u);
  fs::remove_all(root);
}

TEST(SequencePattern, APlainSpecExpandsToItself) {
  const auto one = io::expand_sequence_pattern("synthetic:automotive_2d");
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].source, "synthetic:automotive_2d");
  EXPECT_FALSE(io::is_sequence_pattern("radarscenes:/d/sequence_1:radar1"));
  EXPECT_TRUE(io::is_sequence_pattern("radarscenes:/d/sequence_*:radar1"));
  EXPECT_THROW(io::expand_sequence_pattern("/data/*.csv"), InputError);
}

}  // namespace
}  // namespace rave::test
