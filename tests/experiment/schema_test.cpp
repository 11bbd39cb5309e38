#include "rave/experiment/schema.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

#include "../io/dataset_files.hpp"
#include "rave/error.hpp"

using ::testing::HasSubstr;
namespace ex = rave::experiment;

namespace {

const std::string kConfig = std::string(RAVE_SOURCE_DIR) + "/configs/default.toml";

const std::string kExperiment =
    "[experiment]\nthreads = 3\n"
    "[[pipeline]]\nname = \"a\"\nconfig = \"" +
    kConfig +
    "\"\n"
    "[[pipeline]]\nname = \"b\"\nlabel = \"B, no filter\"\n"
    "config = \"" +
    kConfig +
    "\"\nfilter = false\n"
    "[[sequence]]\nname = \"urban\"\npath = \"synthetic:vehicle_urban_3d\"\n"
    "[[sequence]]\nname = \"rec\"\npath = \"data/seq\"\n"
    "radar_rpy_deg = [0, 0, 90]\nradar_translation = [1, 2, 3]\n";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const rave::InputError& e) {
    return e.what();
  }
  return "";
}

std::string error_of(const std::string& text) {
  return error_of([&] { ex::parse_experiment(text, "/x/exp.toml", ex::Sequences::required); });
}

}  // namespace

TEST(Schema, ReadsPipelinesSequencesAndDefaultTable) {
  const ex::Experiment e =
      ex::parse_experiment(kExperiment, "/x/exp.toml", ex::Sequences::required);
  EXPECT_EQ(e.threads, 3);
  ASSERT_EQ(e.pipelines.size(), 2u);
  EXPECT_EQ(e.pipelines[0].label, "a");  // the label defaults to the name
  EXPECT_TRUE(e.pipelines[0].config.pipeline.filter.enabled);
  EXPECT_EQ(e.pipelines[1].label, "B, no filter");
  EXPECT_FALSE(e.pipelines[1].config.pipeline.filter.enabled);
  ASSERT_EQ(e.sequences.size(), 2u);
  EXPECT_EQ(e.sequences[0].path, "synthetic:vehicle_urban_3d");  // not made relative
  EXPECT_EQ(e.sequences[1].path, "/x/data/seq");
  EXPECT_EQ(e.sequences[1].options.radar_translation, Eigen::Vector3d(1, 2, 3));
  // yaw 90 deg: the radar's x axis is the body's y axis.
  const Eigen::Vector3d x_in_body =
      e.sequences[1].options.radar_rotation * Eigen::Vector3d::UnitX();
  EXPECT_NEAR((x_in_body - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
  ASSERT_EQ(e.tables.size(), 1u);
  EXPECT_EQ(e.tables[0].name, "all");
  EXPECT_EQ(e.tables[0].pipelines, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(e.tables[0].sequences, (std::vector<std::size_t>{0, 1}));
}

TEST(Schema, TablesAndPlotsNamePipelinesAndSequences) {
  const ex::Experiment e = ex::parse_experiment(
      kExperiment +
          "[[table]]\nname = \"t\"\npipelines = [\"b\"]\nsequences = [\"rec\", \"urban\"]\n"
          "[plots]\npipelines = [\"b\", \"a\"]\n",
      "/x/exp.toml", ex::Sequences::required);
  ASSERT_EQ(e.tables.size(), 1u);
  EXPECT_EQ(e.tables[0].title, "t");
  EXPECT_EQ(e.tables[0].pipelines, (std::vector<std::size_t>{1}));
  EXPECT_EQ(e.tables[0].sequences, (std::vector<std::size_t>{1, 0}));
  EXPECT_EQ(e.plot_pipelines, (std::vector<std::string>{"b", "a"}));
}

TEST(Schema, ErrorsNameLineTableAndKey) {
  EXPECT_THAT(error_of("[[pipeline]]\nname = \"a\"\nconfig = \"x.toml\"\ncolour = 3\n"),
              HasSubstr("exp.toml:4: [[pipeline]] 1: unknown key 'colour'; expected one of"));
  EXPECT_THAT(error_of(kExperiment + "[[pipeline]]\nname = \"a\"\nconfig = \"" + kConfig + "\"\n"),
              HasSubstr("[[pipeline]] 3: key 'name': expected a unique name, found 'a' twice"));
  EXPECT_THAT(error_of(kExperiment + "[[table]]\nname = \"t\"\npipelines = [\"c\"]\n"),
              HasSubstr("[[table]] 1: key 'pipelines': expected names from a, b, found 'c'"));
  EXPECT_THAT(error_of(kExperiment + "[plots]\npipelines = [\"c\"]\n"),
              HasSubstr("key 'plots.pipelines': expected names from a, b, found 'c'"));
  EXPECT_THAT(error_of("[experiment]\nthreads = 0\n"),
              HasSubstr("exp.toml:2: key 'experiment.threads': expected an integer from 1 to 256"));
  EXPECT_THAT(error_of(kExperiment + "[sequences]\n"), HasSubstr("unknown table 'sequences'"));
  EXPECT_THAT(error_of(kExperiment + "[[sequence]]\nname = \"s\"\npath = \"p\"\n"
                                     "radar_rpy_deg = [0, 0]\n"),
              HasSubstr("key 'radar_rpy_deg': expected an array of 3 finite numbers"));
  EXPECT_THAT(error_of("[[pipeline]]\nname = \"a\"\nconfig = \"missing.toml\"\n"),
              HasSubstr("/x/missing.toml: cannot open config file"));
}

TEST(Schema, SequencesMayComeFromTheCommandLine) {
  const std::string pipelines_only = "[[pipeline]]\nname = \"a\"\nconfig = \"" + kConfig + "\"\n";
  EXPECT_THAT(error_of(pipelines_only), HasSubstr("expected at least one [[sequence]] table"));
  ex::Experiment e = ex::parse_experiment(pipelines_only, "/x/exp.toml", ex::Sequences::optional);
  EXPECT_TRUE(e.sequences.empty());
  ex::use_only_sequence(e, {"run", "run.bag", {}});
  ASSERT_EQ(e.sequences.size(), 1u);
  EXPECT_EQ(e.tables[0].sequences, (std::vector<std::size_t>{0}));
}

TEST(Schema, FileNamesKeepOnlySafeCharacters) {
  EXPECT_EQ(ex::file_name("radar 3/front:x.csv"), "radar_3_front_x.csv");
  EXPECT_EQ(ex::file_name("ok-name_1.2"), "ok-name_1.2");
}

namespace {

namespace fs = std::filesystem;

const std::string kOnePipeline = "[[pipeline]]\nname = \"a\"\nconfig = \"" + kConfig + "\"\n";

}  // namespace

TEST(Schema, ASequencePatternExpandsInTheDataSetsOrderUnderTheDataRoot) {
  const fs::path root = rave::test::fresh_folder("schema_pattern");
  for (const char* name : {"sequence_10", "sequence_2"}) {
    rave::test::RadarScenesFiles files;
    files.sensors = {{1, 3.6, -0.8, -1.4}, {2, 3.8, -0.7, -0.4}};
    files.odometry = {{0, 0, 0, 0, 1, 0}};
    rave::test::write_radarscenes(files, root / name);
  }
  const std::string text = kOnePipeline +
                           "[[sequence]]\nname = \"rs\"\n"
                           "pattern = \"radarscenes:{data_root}/sequence_*:radar*\"\n";
  const ex::Experiment e = ex::parse_experiment(text, "/x/exp.toml", ex::Sequences::required, root);
  ASSERT_EQ(e.sequences.size(), 4u);
  EXPECT_EQ(e.sequences[0].name, "rs/sequence_2/radar1");
  EXPECT_EQ(e.sequences[3].name, "rs/sequence_10/radar2");
  EXPECT_EQ(e.sequences[3].path.string(),
            "radarscenes:" + (root / "sequence_10").string() + ":radar2");
}

TEST(Schema, APatternNeedingADataRootWithoutOneNamesTheKey) {
  const std::string text =
      kOnePipeline + "[[sequence]]\npattern = \"radarscenes:{data_root}/sequence_*:radar*\"\n";
  const std::string message = error_of(text);
  EXPECT_THAT(message, HasSubstr("pattern"));
  EXPECT_THAT(message, HasSubstr("data root"));
}
