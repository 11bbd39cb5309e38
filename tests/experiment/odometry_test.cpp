// The odometry table (rave/experiment/odometry.hpp) on the committed nuScenes scene-0061 excerpt
// (front and left radars, 1.6 s, about 14 m: RPE over 10 m segments only).
#include "rave/experiment/odometry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "rave/experiment/runner.hpp"
#include "rave/motion/dead_reckoning.hpp"
#include "tests/harness/file_bytes.hpp"

namespace fs = std::filesystem;
namespace ex = rave::experiment;
using ::testing::HasSubstr;

// Named: the test executable is a unity build, and other files have a kConfig of their own.
namespace odometry_test {
namespace {

const fs::path kRig = fs::path(RAVE_TEST_DATA_DIR) / "nuscenes_0061_rig_excerpt";
const std::string kConfig = std::string(RAVE_SOURCE_DIR) + "/configs/default.toml";

ex::Experiment rig_experiment(const fs::path& folder, const std::string& rig_keys = "") {
  const std::string text = "[[pipeline]]\nname = \"default\"\nconfig = \"" + kConfig +
                           "\"\n"
                           "[[rig]]\nname = \"n61\"\npath = \"" +
                           (kRig / "radars.toml").string() + "\"\ntruth = \"" +
                           (kRig / "vehicle.csv").string() + "\"\n" + rig_keys;
  return ex::parse_experiment(text, folder / "exp.toml", ex::Sequences::required);
}

ex::OdometryResult run(const ex::Experiment& experiment) {
  rave::PluginRegistry registry;
  ex::load_plugins(experiment, registry);
  return ex::run_odometry(experiment, registry);
}

const ex::OdometryRun& row(const ex::OdometryResult& result, const std::string& variant) {
  for (const ex::OdometryRun& r : result.runs) {
    if (r.variant == variant) return r;
  }
  throw std::runtime_error("no row " + variant);
}

// The rows' variants in the table's order.
std::vector<std::string> variants_of(const ex::OdometryResult& result) {
  std::vector<std::string> variants;
  for (const ex::OdometryRun& r : result.runs) variants.push_back(r.variant);
  return variants;
}

double t_rel_10(const rave::TrajectoryScore& s) { return s.rpe.at(0).t_rel; }
double r_rel_10(const rave::TrajectoryScore& s) { return s.rpe.at(0).r_rel; }

// A gyro file of the truth's yaw rate plus `bias` [rad/s], at the truth's stamps.
fs::path write_gyro(const fs::path& folder, double bias) {
  std::string text = "stamp,gyro_z,ax,ay\n";
  for (const rave::motion::VehicleSample& s :
       rave::motion::read_vehicle_csv(kRig / "vehicle.csv")) {
    char line[96];
    std::snprintf(line, sizeof line, "%.6f,%.6f,0,0\n", s.pose.stamp, s.yaw_rate + bias);
    text += line;
  }
  const fs::path file = folder / ("imu_" + std::to_string(bias) + ".csv");
  rave::test::write_bytes(file, text);
  return file;
}

}  // namespace

// Without a gyro: the truth's floor, the fused rig and each radar alone under the no-slip
// assumption; the floor is the truth integrated, exactly.
TEST(Odometry, ARigWithoutAGyroHasTheFloorTheFusedRigAndEachRadarWithoutSlip) {
  const rave::test::TempFolder folder("odometry_rows");
  const ex::OdometryResult result = run(rig_experiment(folder.dir));
  const std::vector<std::string> variants = variants_of(result);
  EXPECT_EQ(variants,
            (std::vector<std::string>{"floor", "fused_detections", "front_noslip", "left_noslip"}));

  const auto truth = rave::motion::read_vehicle_csv(kRig / "vehicle.csv");
  const auto floor = rave::score_trajectory(
      rave::motion::integrate(rave::motion::body_from_vehicle(truth)), truth);
  EXPECT_EQ(t_rel_10(row(result, "floor").trajectory), t_rel_10(floor));

  const ex::OdometryRun& fused = row(result, "fused_detections");
  EXPECT_EQ(fused.pipeline, "default");
  EXPECT_EQ(fused.motion, "fused (detections)");
  EXPECT_DOUBLE_EQ(fused.body.coverage, 1.0);  // every output step has a scan
  ASSERT_GT(fused.trajectory.rpe.at(0).segments, 0u);
  EXPECT_TRUE(std::isfinite(t_rel_10(fused.trajectory)));
  EXPECT_TRUE(std::isfinite(fused.body.yaw_rate_rmse));
  // No slip: the lateral velocity is assumed, not measured.
  EXPECT_TRUE(row(result, "front_noslip").no_slip);
  EXPECT_TRUE(std::isnan(row(result, "front_noslip").body.lateral_rmse));
}

// With a gyro the fused rows fuse it (sd 0.005 rad/s at every step). The excerpt's two radars
// alone give a poor yaw rate (0.16 rad/s RMS); a gyro equal to the truth's yaw rate brings it to
// 0.0065 and the rotation error to 0.026 deg/m against the floor's 0.012. Its bias is not a
// state: a gyro 0.1 rad/s off moves the fused yaw rate by about as much (0.101 RMS), as the
// excerpt is too short for the heading aid. The single radars take their heading from it.
TEST(Odometry, TheGyroRowsFuseTheGyro) {
  const rave::test::TempFolder folder("odometry_gyro");
  const ex::OdometryResult exact =
      run(rig_experiment(folder.dir, "gyro = \"" + write_gyro(folder.dir, 0.0).string() + "\"\n"));
  const ex::OdometryResult biased =
      run(rig_experiment(folder.dir, "gyro = \"" + write_gyro(folder.dir, 0.1).string() + "\"\n"));
  const ex::OdometryRun& without = row(exact, "fused_detections");
  const ex::OdometryRun& with = row(exact, "fused_detections_gyro");
  EXPECT_FALSE(with.yaw_from_gyro);  // the fused yaw rate's, with the gyro in it
  EXPECT_GT(without.body.yaw_rate_rmse, 0.1);
  EXPECT_LT(with.body.yaw_rate_rmse, 0.01);
  EXPECT_NEAR(r_rel_10(with.trajectory), r_rel_10(row(exact, "floor").trajectory), 0.03);
  EXPECT_NEAR(row(biased, "fused_detections_gyro").body.yaw_rate_rmse, 0.1, 0.03);
  EXPECT_NEAR(r_rel_10(row(exact, "front_gyro").trajectory),
              r_rel_10(row(exact, "floor").trajectory), 0.005);
  // The fused motion without the gyro is the same in both.
  EXPECT_EQ(t_rel_10(row(exact, "fused_detections").trajectory),
            t_rel_10(row(biased, "fused_detections").trajectory));
}

// The files: each run's trajectory, the fused body motion, the truth's poses, the tables. The
// fused body motion as written, integrated again, scores as the table says (to its rounding).
TEST(Odometry, WritesTheTablesTrajectoriesAndBodyMotion) {
  const rave::test::TempFolder folder("odometry_files");
  const ex::Experiment experiment =
      rig_experiment(folder.dir, "[odometry]\nsingle_radars = false\n");
  const ex::OdometryResult result = run(experiment);
  ASSERT_EQ(result.runs.size(), 2u);
  ex::write_odometry(folder.dir, experiment, result);
  const fs::path odometry = folder.dir / "odometry";
  EXPECT_TRUE(fs::exists(odometry / "n61__truth_poses.tum"));
  EXPECT_TRUE(fs::exists(odometry / "truth__n61__floor.tum"));
  ASSERT_TRUE(fs::exists(odometry / "default__n61__fused_detections.body.csv"));
  const auto truth = rave::motion::read_vehicle_csv(kRig / "vehicle.csv");
  const auto again = rave::score_trajectory(
      rave::motion::integrate(
          rave::motion::read_body_csv(odometry / "default__n61__fused_detections.body.csv")),
      truth);
  EXPECT_NEAR(t_rel_10(again), t_rel_10(row(result, "fused_detections").trajectory), 1e-3);
  EXPECT_EQ(rave::motion::read_tum(odometry / "default__n61__fused_detections.tum").size(),
            row(result, "fused_detections").poses.size());

  const std::string markdown = rave::test::read_bytes(folder.dir / "odometry.md");
  EXPECT_THAT(markdown, HasSubstr("## n61\n"));
  EXPECT_THAT(markdown, HasSubstr("| truth | speed + yaw rate (the floor) |"));
  EXPECT_THAT(markdown, HasSubstr("| default | fused (detections) | **"));  // the only estimate
  const std::string csv = rave::test::read_bytes(folder.dir / "odometry.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);  // header + 2 rows
  EXPECT_THAT(csv, HasSubstr("\nn61,default,default,fused_detections,fused (detections),false,"));
}

// Several fusions: one row each (and one with the gyro each), in the file's order, before the
// single radars; the filter fusion's motion is not the detection fusion's.
TEST(Odometry, EachFusionMethodHasItsRows) {
  const rave::test::TempFolder folder("odometry_fusions");
  const ex::OdometryResult result = run(
      rig_experiment(folder.dir, "gyro = \"" + write_gyro(folder.dir, 0.0).string() +
                                     "\"\n[odometry]\nfusion = [\"detections\", \"filter\"]\n"));
  const std::vector<std::string> variants = variants_of(result);
  EXPECT_EQ(variants, (std::vector<std::string>{"floor", "fused_detections",
                                                "fused_detections_gyro", "fused_filter",
                                                "fused_filter_gyro", "front_gyro", "left_gyro"}));
  EXPECT_EQ(row(result, "fused_filter").motion, "fused (filter)");
  EXPECT_NE(t_rel_10(row(result, "fused_filter").trajectory),
            t_rel_10(row(result, "fused_detections").trajectory));
}

// The oracle and calibration rows: with the truth's yaw rate the heading is the floor's, and such a
// row is never in bold; the
// excerpt's radars have too few usable scans (15, 16) for a mounting yaw, so the calibrated rows
// are the plain ones and the notes say why.
TEST(Odometry, TruthYawAndCalibratedRowsFollowEachFusedRow) {
  const rave::test::TempFolder folder("odometry_oracle");
  const ex::Experiment experiment = rig_experiment(
      folder.dir, "[odometry]\nsingle_radars = false\ncalibrate_yaw = true\ntruth_yaw = true\n");
  const ex::OdometryResult result = run(experiment);
  const std::vector<std::string> variants = variants_of(result);
  EXPECT_EQ(variants, (std::vector<std::string>{
                          "floor", "fused_detections", "fused_detections_truthyaw",
                          "fused_detections_calibrated", "fused_detections_calibrated_truthyaw"}));
  EXPECT_NEAR(r_rel_10(row(result, "fused_detections_truthyaw").trajectory),
              r_rel_10(row(result, "floor").trajectory), 0.005);
  EXPECT_EQ(t_rel_10(row(result, "fused_detections_calibrated").trajectory),
            t_rel_10(row(result, "fused_detections").trajectory));
  EXPECT_THAT(result.notes, ::testing::Contains(HasSubstr(
                                "n61: default, detections: front: mounting yaw not estimated")));
  // The oracle rows share the fused rows' speed columns, yet only the estimates are in bold.
  const std::string markdown = ex::odometry_markdown(experiment, result);
  for (std::size_t at = markdown.find("the truth's yaw rate |"); at != std::string::npos;
       at = markdown.find("the truth's yaw rate |", at + 1)) {
    const std::string line = markdown.substr(at, markdown.find('\n', at) - at);
    EXPECT_EQ(line.find("**"), std::string::npos) << line;
  }
  EXPECT_THAT(markdown, HasSubstr("| (truth) |"));
}

// Each radar alone with the truth's yaw rate: the issue's "best single radar (with the true yaw
// rate)". It follows the radar's own row, takes the floor's heading (r_rel within 0.005 deg/m, as
// the gyro rows), measures its lateral velocity (no slip is not assumed) and is an oracle row.
TEST(Odometry, TruthYawAddsEachRadarWithTheTruthsYawRate) {
  const rave::test::TempFolder folder("odometry_single_oracle");
  const ex::OdometryResult result =
      run(rig_experiment(folder.dir, "[odometry]\ntruth_yaw = true\n"));
  const std::vector<std::string> variants = variants_of(result);
  EXPECT_EQ(variants, (std::vector<std::string>{"floor", "fused_detections",
                                                "fused_detections_truthyaw", "front_noslip",
                                                "front_truthyaw", "left_noslip", "left_truthyaw"}));
  const ex::OdometryRun& front = row(result, "front_truthyaw");
  EXPECT_TRUE(front.oracle);
  EXPECT_FALSE(front.no_slip);
  EXPECT_TRUE(std::isfinite(front.body.lateral_rmse));
  EXPECT_NEAR(r_rel_10(front.trajectory), r_rel_10(row(result, "floor").trajectory), 0.005);
  EXPECT_FALSE(row(result, "front_noslip").oracle);
}

// With truth_yaw the fused rows are compared with the best single radar with the truth's yaw
// rate: the difference of their speed RMSEs (with its bootstrap interval on a drive long enough:
// trajectory_test's) in the csv and in a table of its own; the single rows carry none.
TEST(Odometry, FusedRowsAreComparedWithTheBestSingleRadar) {
  const rave::test::TempFolder folder("odometry_best_single");
  const ex::Experiment experiment = rig_experiment(folder.dir, "[odometry]\ntruth_yaw = true\n");
  const ex::OdometryResult result = run(experiment);
  const ex::OdometryRun& fused = row(result, "fused_detections");
  const ex::OdometryRun& front = row(result, "front_truthyaw");
  const ex::OdometryRun& left = row(result, "left_truthyaw");
  const ex::OdometryRun& best = front.body.speed_rmse < left.body.speed_rmse ? front : left;
  const ex::OdometryRun& best_poses =
      front.body.pose_speed_rmse < left.body.pose_speed_rmse ? front : left;
  EXPECT_EQ(fused.best_single_column, best.motion);
  EXPECT_EQ(fused.best_single_poses, best_poses.motion);
  const rave::RmseDifference& column = fused.speed_vs_best_single;
  const rave::RmseDifference& poses = fused.pose_speed_vs_best_single;
  EXPECT_NEAR(column.value, fused.body.speed_rmse - best.body.speed_rmse, 1e-12);
  EXPECT_NEAR(poses.value, fused.body.pose_speed_rmse - best_poses.body.pose_speed_rmse, 1e-12);
  // The excerpt's 1.6 s are less than five of the bootstrap's 2 s blocks: no interval.
  EXPECT_TRUE(std::isnan(column.low));
  EXPECT_TRUE(std::isnan(poses.high));
  EXPECT_TRUE(row(result, "fused_detections_truthyaw").best_single_column.empty());  // an oracle
  EXPECT_TRUE(best.best_single_column.empty());
  EXPECT_THAT(ex::odometry_csv(result), HasSubstr(",best_single,speed_minus_best_single,"));
  EXPECT_THAT(ex::odometry_markdown(experiment, result),
              HasSubstr("| default | fused (detections) | +0."));
}

// With unaided = true each fused row is followed by the same fusion without the heading aid, and
// the aid moves nothing but the yaw rate. (How much it moves it is heading_aid_test's: on this
// 1.6 s excerpt the fused start is 0.1 rad off over the one candidate second, too far for the
// registration's 40 iterations, so no change is registered here.)
TEST(Odometry, UnaidedRowsFollowEachFusedRowAndDifferInTheYawRateOnly) {
  const rave::test::TempFolder folder("odometry_unaided");
  const ex::OdometryResult result =
      run(rig_experiment(folder.dir, "[odometry]\nsingle_radars = false\nunaided = true\n"));
  const std::vector<std::string> variants = variants_of(result);
  EXPECT_EQ(variants,
            (std::vector<std::string>{"floor", "fused_detections", "fused_detections_unaided"}));
  const auto& aided = row(result, "fused_detections").body_motion;
  const auto& unaided = row(result, "fused_detections_unaided").body_motion;
  ASSERT_EQ(aided.size(), unaided.size());
  ASSERT_GT(aided.size(), 20u);
  for (std::size_t k = 0; k < aided.size(); ++k) {
    EXPECT_EQ(aided[k].status, unaided[k].status);
    if (!aided[k].usable()) continue;
    EXPECT_EQ(aided[k].motion.linear, unaided[k].motion.linear);
    for (int i : rave::motion::kPlanarAxes) {
      for (int j : rave::motion::kPlanarAxes) {
        EXPECT_EQ(aided[k].covariance(i, j), unaided[k].covariance(i, j));
      }
    }
  }
}

// identify_noise = true repeats the filter fusion's rows with the noise identified first (and
// notes what it found), not the other fusions'. The excerpt is too short to identify from
// (Cli.RigEstimateIdentifiesTheFilterNoise...): the note says so and the rows equal the plain
// filter fusion's.
TEST(Odometry, IdentifiedNoiseRowsFollowTheFilterFusionsOnly) {
  const rave::test::TempFolder folder("odometry_identified");
  const ex::OdometryResult result = run(
      rig_experiment(folder.dir,
                     "[odometry]\nsingle_radars = false\nfusion = [\"detections\", \"filter\"]\n"
                     "identify_noise = true\n"));
  EXPECT_EQ(variants_of(result),
            (std::vector<std::string>{"floor", "fused_detections", "fused_filter",
                                      "fused_filter_identified"}));
  EXPECT_EQ(row(result, "fused_filter_identified").motion, "fused (filter, noise identified)");
  EXPECT_EQ(row(result, "fused_filter_identified").body_motion[30].motion.linear,
            row(result, "fused_filter").body_motion[30].motion.linear);
  EXPECT_EQ(std::count_if(result.notes.begin(), result.notes.end(),
                          [](const std::string& note) {
                            return note.find(
                                       "n61: default, filter (noise identified): filter "
                                       "noise not identified: 36 radar estimates") !=
                                   std::string::npos;
                          }),
            1);
}

// The unaided rows repeat their aided row's calibration: its errors are noted once.
TEST(Odometry, UnaidedCalibratedRowsDoNotRepeatTheMountingNotes) {
  const rave::test::TempFolder folder("odometry_unaided_notes");
  const ex::OdometryResult result = run(rig_experiment(
      folder.dir, "[odometry]\nsingle_radars = false\ncalibrate_yaw = true\nunaided = true\n"));
  EXPECT_EQ(std::count_if(result.notes.begin(), result.notes.end(),
                          [](const std::string& note) {
                            return note.find("n61: default, detections: front: mounting yaw") !=
                                   std::string::npos;
                          }),
            1);
}

// A rig's time_offset moves every radar's scans onto the truth's clock: the fused steps are the
// same motion 0.05 s later (the steps and windows are relative, so only rounding differs). (The
// excerpt's 1.6 s are too short for the clock offset column: it needs 20 rows 0.55 s inside.)
TEST(Odometry, ARigsTimeOffsetMovesEveryStepOntoTheTruthsClock) {
  const rave::test::TempFolder folder("odometry_clock");
  const std::string keys = "[odometry]\nsingle_radars = false\n";
  const ex::OdometryResult given = run(rig_experiment(folder.dir, keys));
  const ex::OdometryResult moved = run(rig_experiment(folder.dir, "time_offset = 0.05\n" + keys));
  const auto& a = row(given, "fused_detections").body_motion;
  const auto& b = row(moved, "fused_detections").body_motion;
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 20u);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_NEAR(b[k].stamp - a[k].stamp, 0.05, 1e-9);
    EXPECT_NEAR((b[k].motion.linear - a[k].motion.linear).norm(), 0.0, 1e-6);
    EXPECT_NEAR((b[k].motion.angular - a[k].motion.angular).norm(), 0.0, 1e-6);
  }
}

// A rig whose truth cannot be read stops the table with the file's name.
TEST(Odometry, AMissingTruthNamesTheFile) {
  const rave::test::TempFolder folder("odometry_missing");
  const std::string text = "[[pipeline]]\nname = \"default\"\nconfig = \"" + kConfig +
                           "\"\n[[rig]]\nname = \"n61\"\npath = \"" +
                           (kRig / "radars.toml").string() + "\"\ntruth = \"nowhere.csv\"\n";
  const ex::Experiment experiment =
      ex::parse_experiment(text, folder.dir / "exp.toml", ex::Sequences::required);
  try {
    run(experiment);
    FAIL() << "expected an InputError";
  } catch (const rave::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("nowhere.csv"));
  }
}

}  // namespace odometry_test
