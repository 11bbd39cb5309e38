#include "rave/experiment/schema.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

#include "../io/dataset_files.hpp"
#include "rave/error.hpp"

using ::testing::HasSubstr;
namespace ex = rave::experiment;

namespace {

// A config whose file enables the feasibility filter, so that the experiment's `filter = false`
// switch shows.
const std::string kConfig = std::string(RAVE_SOURCE_DIR) + "/configs/paper/ransac_ls_filter.toml";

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
              HasSubstr("/x/exp.toml:1: [[pipeline]] 1: key 'config': expected a pipeline config "
                        "(relative to the experiment file), found none at /x/missing.toml"));
  EXPECT_THAT(error_of("[[sweep]]\nname = \"s\"\nconfig = \"missing.toml\"\n"),
              HasSubstr("key 'config': expected a pipeline config (relative to the experiment "
                        "file), found none at /x/missing.toml"));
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

namespace {

const std::string kSweep = kExperiment + "[[sweep]]\nname = \"r\"\nconfig = \"" + kConfig +
                           "\"\nseeds = 2\n"
                           "[sweep.values]\n"
                           "rejector.inlier_threshold = [0.1, 0.2]\n"
                           "filter.window = [3, 4, 5]\n";

const rave::PluginOption* option(const ex::PipelineSpec& p, const std::string& key) {
  for (const auto& o : p.config.pipeline.rejector.options) {
    if (o.key == key) return &o;
  }
  return nullptr;
}

}  // namespace

TEST(Schema, ASweepGridMakesOnePipelinePerCombinationInTheFilesOrder) {
  const ex::Experiment e = ex::parse_experiment(kSweep, "/x/exp.toml", ex::Sequences::required);
  ASSERT_EQ(e.pipelines.size(), 2u + 6u);
  EXPECT_EQ(e.pipelines[2].name, "r[inlier_threshold=0.1,window=3]");
  EXPECT_EQ(e.pipelines[3].name, "r[inlier_threshold=0.1,window=4]");  // the last key fastest
  EXPECT_EQ(e.pipelines[7].name, "r[inlier_threshold=0.2,window=5]");
  EXPECT_EQ(e.pipelines[7].label, "r [inlier_threshold=0.2, window=5]");
  EXPECT_EQ(e.pipelines[7].config.pipeline.filter.window, 5);
  ASSERT_NE(option(e.pipelines[7], "inlier_threshold"), nullptr);
  EXPECT_DOUBLE_EQ(option(e.pipelines[7], "inlier_threshold")->double_value, 0.2);
  EXPECT_EQ(e.pipelines[7].sweep, "r");
  EXPECT_EQ(
      e.pipelines[7].sweep_values,
      (std::vector<ex::SweepValue>{{"rejector.inlier_threshold", "0.2"}, {"filter.window", "5"}}));
  EXPECT_EQ(e.sweep_keys, (std::vector<std::string>{"rejector.inlier_threshold", "filter.window"}));
  // A sweep's seeds make the experiment seeded; the others run once.
  EXPECT_TRUE(e.seeded);
  EXPECT_TRUE(e.statistics);
  EXPECT_EQ(e.pipelines[0].seeds, 1);
  EXPECT_EQ(e.pipelines[2].seeds, 2);
  EXPECT_EQ(e.tables[0].pipelines.size(), 8u);
}

TEST(Schema, ATableNamesASweepForAllOfItsPipelines) {
  const ex::Experiment e = ex::parse_experiment(
      kSweep + "[[table]]\nname = \"t\"\npipelines = [\"a\", \"r\"]\nbaseline = \"a\"\n",
      "/x/exp.toml", ex::Sequences::required);
  EXPECT_EQ(e.tables[0].pipelines, (std::vector<std::size_t>{0, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(e.tables[0].baseline, 0u);
}

TEST(Schema, AZipSweepPairsTheValues) {
  const std::string text = kExperiment + "[[sweep]]\nname = \"z\"\nconfig = \"" + kConfig +
                           "\"\nmode = \"zip\"\n"
                           "values = { \"rejector.min_iterations\" = [5, 50], "
                           "\"rejector.max_iterations\" = [10, 100] }\n";
  const ex::Experiment e = ex::parse_experiment(text, "/x/exp.toml", ex::Sequences::required);
  ASSERT_EQ(e.pipelines.size(), 4u);
  EXPECT_EQ(e.pipelines[2].name, "z[min_iterations=5,max_iterations=10]");
  EXPECT_EQ(e.pipelines[3].name, "z[min_iterations=50,max_iterations=100]");
  EXPECT_FALSE(e.seeded);
  EXPECT_TRUE(e.statistics);
}

TEST(Schema, AKeyWithOneValueIsSetButLeftOutOfTheNames) {
  const std::string text = kExperiment + "[[sweep]]\nname = \"f\"\nconfig = \"" + kConfig +
                           "\"\n[sweep.values]\nrejector.adaptive = [false]\n"
                           "rejector.max_iterations = [10, 100]\n";
  const ex::Experiment e = ex::parse_experiment(text, "/x/exp.toml", ex::Sequences::required);
  ASSERT_EQ(e.pipelines.size(), 4u);
  EXPECT_EQ(e.pipelines[2].name, "f[max_iterations=10]");
  EXPECT_EQ(e.pipelines[2].sweep_values.front(), (ex::SweepValue{"rejector.adaptive", "false"}));
}

TEST(Schema, BadSweepKeysAndValuesNameTheLineAndKey) {
  const std::string head =
      kExperiment + "[[sweep]]\nname = \"r\"\nconfig = \"" + kConfig + "\"\n[sweep.values]\n";
  // kExperiment has 18 lines; the values start at line 23.
  EXPECT_THAT(error_of(head + "rejectr.inlier_threshold = [0.1]\n"),
              HasSubstr("exp.toml:23: [[sweep]] 1: key 'values.rejectr.inlier_threshold': "
                        "expected a config key TABLE.KEY"));
  EXPECT_THAT(error_of(head + "filter.window = [3, 0]\n"),
              HasSubstr("exp.toml:23: [[sweep]] 1: key 'values.filter.window' = 0: "));
  EXPECT_THAT(error_of(head + "filter.window = [3, 0]\n"),
              HasSubstr("key 'filter.window': expected an integer from 1 to 1000, found the "
                        "integer 0"));
  EXPECT_THAT(error_of(head + "filter.windw = [3]\n"),
              HasSubstr("exp.toml:23: [[sweep]] 1: key 'values.filter.windw' = 3: "));
  EXPECT_THAT(error_of(head + "filter.window = 3\n"),
              HasSubstr("key 'values.filter.window': expected a non-empty list of values"));
  EXPECT_THAT(error_of(head + "filter.window = [[3]]\n"),
              HasSubstr("expected a boolean, number or string"));
  EXPECT_THAT(error_of(kExperiment + "[[sweep]]\nname = \"r\"\nconfig = \"" + kConfig +
                       "\"\nmode = \"cross\"\nvalues = { \"filter.window\" = [3] }\n"),
              HasSubstr("key 'mode': expected \"grid\" or \"zip\", found the string \"cross\""));
  EXPECT_THAT(error_of(kExperiment + "[[sweep]]\nname = \"r\"\nconfig = \"" + kConfig +
                       "\"\nmode = \"zip\"\n"
                       "values = { \"filter.window\" = [3], "
                       "\"rejector.max_iterations\" = [1, 2] }\n"),
              HasSubstr("expected 1 values, as many as 'filter.window' (mode = \"zip\"), found 2"));
  EXPECT_THAT(error_of(kExperiment + "[[sweep]]\nname = \"a\"\nconfig = \"" + kConfig +
                       "\"\nvalues = { \"filter.window\" = [3] }\n"),
              HasSubstr("[[sweep]] 1: key 'name': expected a unique name, found 'a' twice"));
  EXPECT_THAT(error_of(kExperiment + "[[sweep]]\nname = \"r\"\nconfig = \"" + kConfig + "\"\n"),
              HasSubstr("[[sweep]] 1: key 'values': expected a table of config keys"));
}

TEST(Schema, SeedsAreDerivedFromTheExperimentSeedAndTheBaselineIsNamed) {
  std::string pipelines = kExperiment.substr(kExperiment.find("[[pipeline]]"));
  pipelines.replace(pipelines.find("filter = false\n"), 15, "filter = false\nseeds = 1\n");
  const ex::Experiment e = ex::parse_experiment(
      "[experiment]\nseeds = 3\nseed = 7\nbaseline = \"a\"\ncatastrophic_bound = 0.5\n" + pipelines,
      "/x/exp.toml", ex::Sequences::required);
  EXPECT_TRUE(e.seeded);
  EXPECT_EQ(e.seed, 7u);
  EXPECT_EQ(e.pipelines[0].seeds, 3);
  EXPECT_EQ(e.pipelines[1].seeds, 1);  // declared deterministic: run once
  EXPECT_DOUBLE_EQ(e.catastrophic_bound, 0.5);
  EXPECT_EQ(e.tables[0].baseline, 0u);
  EXPECT_NE(ex::run_seed(e, 0), ex::run_seed(e, 1));
  ex::Experiment other = e;
  other.seed = 8;
  EXPECT_NE(ex::run_seed(e, 0), ex::run_seed(other, 0));
  EXPECT_THAT(error_of("[experiment]\nbaseline = \"c\"\n" +
                       kExperiment.substr(kExperiment.find("[[pipeline]]"))),
              HasSubstr("key 'experiment.baseline': expected the name of a pipeline, found 'c'"));
  EXPECT_THAT(
      error_of(kExperiment + "[[table]]\nname = \"t\"\npipelines = [\"a\"]\nbaseline = \"b\"\n"),
      HasSubstr("[[table]] 1: key 'baseline': expected one of the table's pipelines"));
  EXPECT_THAT(
      error_of("[experiment]\nseeds = 0\n" + kExperiment.substr(kExperiment.find("[[pipeline]]"))),
      HasSubstr("key 'experiment.seeds': expected an integer from 1 to 10000"));
}

TEST(Schema, WithoutSeedsSweepsOrBaselineTheRunsAreTodays) {
  const ex::Experiment e =
      ex::parse_experiment(kExperiment, "/x/exp.toml", ex::Sequences::required);
  EXPECT_FALSE(e.seeded);
  EXPECT_FALSE(e.statistics);
  EXPECT_TRUE(e.sweep_keys.empty());
  EXPECT_FALSE(e.tables[0].baseline.has_value());
}

// [[rig]]s make the odometry table; with one, no [[sequence]] is needed. {data_root} in a rig's
// paths is the data root, and a relative data root is taken relative to the file once.
TEST(Schema, RigsNeedNoSequencesAndTheOdometryTableNamesItsPipelines) {
  const std::string text = "[experiment]\ndata_root = \"../data\"\n" + kOnePipeline +
                           "[[rig]]\nname = \"car\"\npath = \"{data_root}/car/radars.toml\"\n"
                           "truth = \"{data_root}/car/vehicle.csv\"\ngyro = \"imu.csv\"\n"
                           "[[rig]]\nname = \"van\"\npath = \"/d/van.toml\"\ntruth = \"/d/v.csv\"\n"
                           "time_offset = -0.1\n"
                           "[odometry]\nfusion = \"filter\"\nsingle_radars = false\n"
                           "calibrate_yaw = true\nunaided = true\ntruth_yaw = true\n";
  const ex::Experiment e = ex::parse_experiment(text, "/x/y/exp.toml", ex::Sequences::required);
  EXPECT_TRUE(e.sequences.empty());
  ASSERT_EQ(e.rigs.size(), 2u);
  EXPECT_EQ(e.rigs[0].rig, "/x/data/car/radars.toml");
  EXPECT_EQ(e.rigs[0].truth, "/x/data/car/vehicle.csv");
  EXPECT_EQ(e.rigs[0].gyro, "/x/y/imu.csv");
  EXPECT_TRUE(e.rigs[1].gyro.empty());
  EXPECT_EQ(e.rigs[0].time_offset, 0.0);
  EXPECT_EQ(e.rigs[1].time_offset, -0.1);
  EXPECT_EQ(e.odometry.fusions,
            (std::vector<rave::motion::FusionMethod>{rave::motion::FusionMethod::filter}));
  EXPECT_FALSE(e.odometry.single_radars);
  EXPECT_TRUE(e.odometry.calibrate_yaw);
  EXPECT_TRUE(e.odometry.unaided);
  EXPECT_TRUE(e.odometry.truth_yaw);
  EXPECT_EQ(e.odometry.pipelines, (std::vector<std::size_t>{0}));  // all, by default
}

TEST(Schema, BadRigsAndOdometryKeysNameTheLineAndKey) {
  const std::string rig = "[[rig]]\nname = \"car\"\npath = \"r.toml\"\ntruth = \"v.csv\"\n";
  EXPECT_THAT(error_of(kOnePipeline + rig + "[odometry]\nfusion = \"kalman\"\n"),
              HasSubstr("exp.toml:9: key 'odometry.fusion': expected detections, naive or filter, "
                        "found 'kalman'"));
  EXPECT_THAT(error_of(kOnePipeline + rig + "[odometry]\nfusion = [\"naive\", \"naive\"]\n"),
              HasSubstr("key 'odometry.fusion': expected each method once, found 'naive' twice"));
  EXPECT_THAT(error_of(kOnePipeline + rig + "[odometry]\nfusion = []\n"),
              HasSubstr("key 'odometry.fusion': expected at least one method"));
  EXPECT_THAT(error_of(kOnePipeline + rig + "[odometry]\npipelines = [\"z\"]\n"),
              HasSubstr("key 'odometry.pipelines': expected names from a, found 'z'"));
  EXPECT_THAT(error_of(kOnePipeline + "[[rig]]\nname = \"car\"\npath = \"r.toml\"\n"),
              HasSubstr("[[rig]] 1: key 'truth'"));
  EXPECT_THAT(error_of(kOnePipeline + rig + "time_offset = \"0.1\"\n"),
              HasSubstr("exp.toml:8: [[rig]] 1: key 'time_offset': expected a number"));
  EXPECT_THAT(error_of(kOnePipeline + rig + rig),
              HasSubstr("expected a unique name, found 'car' twice"));
  EXPECT_THAT(
      error_of(kExperiment + "[odometry]\nfusion = \"naive\"\n"),
      HasSubstr("key 'odometry': expected [[rig]] tables for the odometry table to run on"));
}
