#include "rave/config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rave/error.hpp"
#include "tests/harness/input_error.hpp"

using ::testing::HasSubstr;

namespace {

const char* kMinimal = "[rejector]\nplugin = \"ransac\"\n[solver]\nplugin = \"ls\"\n";

std::string config_error(const std::string& text) {
  return rave::test::input_error_of([&] { rave::parse_config(text, "test.toml"); });
}

}  // namespace

TEST(Config, DefaultsAreThePapers) {
  const rave::Config c = rave::parse_config(kMinimal, "test.toml");
  const rave::PipelineOptions& p = c.pipeline;
  EXPECT_EQ(p.dimensions, 0);
  EXPECT_DOUBLE_EQ(p.zero_velocity.max_median_doppler, 0.05);
  EXPECT_DOUBLE_EQ(p.zero_velocity.max_moving_fraction, 0.25);
  EXPECT_EQ(p.filter.window, 5);
  EXPECT_DOUBLE_EQ(p.filter.max_norm_deviation, 7.5);
  EXPECT_DOUBLE_EQ(p.filter.max_acceleration, 10.0);
  EXPECT_EQ(p.rejector.id, "ransac");
  EXPECT_EQ(p.solver.id, "ls");
}

TEST(Config, PluginOptionsAreTypedWithTheirLines) {
  const rave::Config c = rave::parse_config(
      "[rejector]\nplugin = \"ransac\"\ninlier_threshold = 0.2\nmax_iterations = 50\n"
      "adaptive = true\nscore = \"msac\"\n[solver]\nplugin = \"ls\"\n",
      "test.toml");
  const auto& options = c.pipeline.rejector.options;
  ASSERT_EQ(options.size(), 4u);
  auto option = [&](const std::string& key) {
    for (const auto& o : options) {
      if (o.key == key) return o;
    }
    ADD_FAILURE() << "no option " << key;
    return rave::PluginOption{};
  };
  EXPECT_EQ(option("inlier_threshold").type, RAVE_VALUE_DOUBLE);
  EXPECT_DOUBLE_EQ(option("inlier_threshold").double_value, 0.2);
  EXPECT_EQ(option("inlier_threshold").line, 3);
  EXPECT_EQ(option("max_iterations").type, RAVE_VALUE_INT);
  EXPECT_EQ(option("max_iterations").int_value, 50);
  EXPECT_EQ(option("adaptive").type, RAVE_VALUE_BOOL);
  EXPECT_EQ(option("score").type, RAVE_VALUE_STRING);
  EXPECT_EQ(option("score").string_value, "msac");
}

TEST(Config, UnknownKeyNamesKeyLineAndAllowedKeys) {
  const std::string e = config_error(std::string(kMinimal) + "[filter]\nwindow = 5\nwindwo = 3\n");
  EXPECT_THAT(e, HasSubstr("test.toml:7: unknown key 'filter.windwo'"));
  EXPECT_THAT(e, HasSubstr("max_acceleration"));
}

TEST(Config, WrongTypeNamesExpectedAndFound) {
  EXPECT_THAT(
      config_error(std::string(kMinimal) + "[filter]\nwindow = \"five\"\n"),
      HasSubstr(
          "test.toml:6: key 'filter.window': expected an integer, found the string \"five\""));
  EXPECT_THAT(config_error(std::string(kMinimal) + "[zero_velocity]\nenabled = 1\n"),
              HasSubstr("key 'zero_velocity.enabled': expected true or false"));
}

TEST(Config, OutOfRangeNamesTheAllowedRange) {
  EXPECT_THAT(config_error(std::string(kMinimal) + "[zero_velocity]\nmax_moving_fraction = 1.5\n"),
              HasSubstr("key 'zero_velocity.max_moving_fraction': expected a number >= 0 and <= 1, "
                        "found the number 1.5"));
  EXPECT_THAT(config_error(std::string(kMinimal) + "[pipeline]\ndimensions = 4\n"),
              HasSubstr("key 'pipeline.dimensions': expected \"auto\", 2 or 3"));
  EXPECT_THAT(config_error(std::string(kMinimal) + "[gate]\nmin_range = 5.0\nmax_range = 2.0\n"),
              HasSubstr("gate.max_range"));
  EXPECT_THAT(config_error(std::string(kMinimal) + "[selection]\nweak_mode_gate = -2.0\n"),
              HasSubstr("key 'selection.weak_mode_gate': expected a number >= 0 and <= 1000, "
                        "found the number -2"));
}

TEST(Config, NoiseReadsItsScaleFloor) {
  const rave::Config c =
      rave::parse_config(std::string(kMinimal) + "[noise]\nmin_scale = 0.07\n", "t.toml");
  EXPECT_DOUBLE_EQ(c.pipeline.noise.min_scale, 0.07);
  EXPECT_DOUBLE_EQ(rave::parse_config(kMinimal, "t.toml").pipeline.noise.min_scale, 0.0);
  EXPECT_THAT(config_error(std::string(kMinimal) + "[noise]\nmin_scale = -0.1\n"),
              HasSubstr("key 'noise.min_scale': expected a number >= 0 and <= 10, "
                        "found the number -0.1"));
}

TEST(Config, NoiseReadsItsLevel) {
  EXPECT_EQ(rave::parse_config(std::string(kMinimal) + "[noise]\nlevel = \"median\"\n", "t.toml")
                .pipeline.noise.level,
            rave::NoiseLevel::median);
  EXPECT_EQ(rave::parse_config(kMinimal, "t.toml").pipeline.noise.level, rave::NoiseLevel::mean);
  EXPECT_THAT(config_error(std::string(kMinimal) + "[noise]\nlevel = \"mode\"\n"),
              HasSubstr("key 'noise.level': expected \"mean\" or \"median\", found"));
}

TEST(Config, SelectionReadsTheWeakModeGate) {
  const rave::Config c =
      rave::parse_config(std::string(kMinimal) + "[selection]\nweak_mode_gate = 2.0\n", "t.toml");
  EXPECT_DOUBLE_EQ(c.pipeline.selection.weak_mode_gate, 2.0);
  EXPECT_DOUBLE_EQ(rave::parse_config(kMinimal, "t.toml").pipeline.selection.weak_mode_gate, 0.0);
}

TEST(Config, SelectionReadsTheGatesAcceleration) {
  const rave::Config c = rave::parse_config(
      std::string(kMinimal) + "[selection]\ngate_min_acceleration = 1.0\n", "t.toml");
  EXPECT_DOUBLE_EQ(c.pipeline.selection.gate_min_acceleration, 1.0);
  EXPECT_DOUBLE_EQ(rave::parse_config(kMinimal, "t.toml").pipeline.selection.gate_min_acceleration,
                   0.0);
  EXPECT_THAT(config_error(std::string(kMinimal) + "[selection]\ngate_min_acceleration = -1.5\n"),
              HasSubstr("key 'selection.gate_min_acceleration': expected a number >= 0 and <= "
                        "1000, found the number -1.5"));
}

TEST(Config, MissingPluginAndUnknownTableAreErrors) {
  EXPECT_THAT(config_error("[solver]\nplugin = \"ls\"\n"), HasSubstr("missing table [rejector]"));
  EXPECT_THAT(config_error("[rejector]\nthreshold = 1\n[solver]\nplugin = \"ls\"\n"),
              HasSubstr("key 'rejector.plugin': expected the plugin id as a string"));
  EXPECT_THAT(config_error(std::string(kMinimal) + "[filtre]\n"),
              HasSubstr(":5: unknown table 'filtre'"));
}

TEST(Config, InvalidTomlNamesTheLine) {
  EXPECT_THAT(config_error(std::string(kMinimal) + "[filter\n"),
              HasSubstr("test.toml:5: invalid TOML"));
}

TEST(Config, PluginPathIsRelativeToTheConfigFile) {
  const rave::Config c = rave::parse_config(
      std::string("[pipeline]\nplugin_path = [\"my_plugins\", \"/abs\"]\n") + kMinimal,
      "/etc/rave/test.toml");
  ASSERT_EQ(c.plugin_path.size(), 2u);
  EXPECT_EQ(c.plugin_path[0], "/etc/rave/my_plugins");
  EXPECT_EQ(c.plugin_path[1], "/abs");
}

TEST(Config, ShippedConfigsLoad) {
  EXPECT_NO_THROW(rave::load_config(std::string(RAVE_SOURCE_DIR) + "/configs/default.toml"));
}
