// End to end: `rave estimate` + `rave eval` on the recorded excerpt, and the CLI's promises about
// errors (message, non-zero exit, no half-written output).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "rave/motion/trajectory_io.hpp"
#include "tests/harness/file_bytes.hpp"

using ::testing::HasSubstr;

namespace {

const std::string kRave = RAVE_BINARY;
const std::string kExcerpt = std::string(RAVE_TEST_DATA_DIR) + "/radarscenes_108_radar3_excerpt";
const std::string kDefault = std::string(RAVE_SOURCE_DIR) + "/configs/default.toml";

struct CommandResult {
  int exit_code;
  std::string output;  // stdout and stderr
};

CommandResult run(const std::string& arguments) {
  const std::string command = "RAVE_PLUGIN_PATH= " + kRave + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

std::filesystem::path scratch(const std::string& name) { return rave::test::scratch_root() / name; }

double json_field(const std::string& json, const std::string& object, const std::string& key) {
  const std::regex pattern("\"" + object + "\": \\{[^}]*\"" + key + "\": ([-0-9.eE+]+)");
  std::smatch m;
  if (!std::regex_search(json, m, pattern)) return NAN;
  return std::stod(m[1]);
}

}  // namespace

TEST(Cli, EstimateAndEvalOnTheRecordedExcerpt) {
  const auto out = scratch("excerpt.csv");
  std::filesystem::remove(out);
  const CommandResult estimate =
      run("estimate --config " + kDefault + " --scans " + kExcerpt + " --out " + out.string());
  ASSERT_EQ(estimate.exit_code, 0) << estimate.output;
  EXPECT_THAT(estimate.output, HasSubstr("80 scans"));
  const std::string csv = rave::test::read_bytes(out);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "stamp,vx,vy,vz,status,points,inliers,sigma_vx,sigma_vy,sigma_vz,runtime_us");
  const CommandResult eval =
      run("eval --json --estimates " + out.string() + " --truth " + kExcerpt + "/truth.csv");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  // default.toml gives RMSE 0.053 / 0.030 m/s on this excerpt (0.078 / 0.097 on all of radar3).
  // The bounds leave ~30 % for legitimate algorithm changes while still catching a broken
  // estimator: without outlier rejection the full sequence gives 0.81 / 1.14.
  EXPECT_LT(json_field(eval.output, "rmse", "vx"), 0.07) << eval.output;
  EXPECT_LT(json_field(eval.output, "rmse", "vy"), 0.045) << eval.output;
  EXPECT_THAT(eval.output, HasSubstr("\"coverage\": 1"));
  EXPECT_THAT(eval.output, HasSubstr("\"vz_observable\": false"));
  // RadarScenes' radars stamp their scans about 0.1 s after its odometry's clock, from which the
  // truth comes (radar3 over the whole sequence: -0.097 s; this excerpt -0.088 s, 71 rows): the
  // truth matches the estimates best 0.1 s earlier, and the error is smaller there.
  const double offset = json_field(eval.output, "clock_offset", "offset_s");
  EXPECT_GT(offset, -0.12) << eval.output;
  EXPECT_LT(offset, -0.06) << eval.output;
  EXPECT_LT(json_field(eval.output, "clock_offset", "rmse"),
            json_field(eval.output, "clock_offset", "rmse_as_stamped"))
      << eval.output;
}

TEST(Cli, SameSeedSameOutputExceptRuntime) {
  const auto a = scratch("a.csv"), b = scratch("b.csv");
  ASSERT_EQ(
      run("estimate --quiet --config " + kDefault + " --scans " + kExcerpt + " --out " + a.string())
          .exit_code,
      0);
  ASSERT_EQ(
      run("estimate --quiet --config " + kDefault + " --scans " + kExcerpt + " --out " + b.string())
          .exit_code,
      0);
  EXPECT_EQ(rave::test::without_runtime(rave::test::read_bytes(a)),
            rave::test::without_runtime(rave::test::read_bytes(b)));
}

TEST(Cli, BadConfigKeyFailsWithLineAndLeavesNoOutput) {
  const auto config = scratch("bad.toml");
  std::ofstream(config)
      << "[rejector]\nplugin = \"ransac\"\n[solver]\nplugin = \"ls\"\n[filter]\nwindow = 0\n";
  const auto out = scratch("never.csv");
  std::filesystem::remove(out);
  const CommandResult r = run("estimate --config " + config.string() + " --scans " + kExcerpt +
                              " --out " + out.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("bad.toml:6: key 'filter.window': expected an integer from 1"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Cli, BadScanFileFailsWithLineAndLeavesNoOutput) {
  const auto scans = scratch("bad_scans.csv");
  std::ofstream(scans) << "stamp,x,y,z,doppler\n1,1,0,0,-1\n1,2,0,0,-1\n1,3,1,0,-1\n1,1,1,0,-1\n"
                          "2,1,0,0,-1\n2,1,x,0,-1\n";
  const auto out = scratch("never2.csv");
  std::filesystem::remove(out);
  const CommandResult r = run("estimate --config " + kDefault + " --scans " + scans.string() +
                              " --out " + out.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("bad_scans.csv:7: column 'y': expected a number, found 'x'"));
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_TRUE(std::filesystem::is_empty(out.parent_path()) ||
              !std::filesystem::exists(out.string() + ".tmp"));
  const CommandResult skipped = run("estimate --skip-bad-rows --config " + kDefault + " --scans " +
                                    scans.string() + " --out " + out.string());
  EXPECT_EQ(skipped.exit_code, 0) << skipped.output;
  EXPECT_THAT(skipped.output, HasSubstr("skipped 1 bad row(s)"));
}

TEST(Cli, StatsAndInliersFiles) {
  const auto out = scratch("stats.csv"), inliers = scratch("inliers.csv");
  const CommandResult r =
      run("estimate --quiet --stats --inliers " + inliers.string() + " --config " + kDefault +
          " --scans " + kExcerpt + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = rave::test::read_bytes(out);
  EXPECT_THAT(csv.substr(0, csv.find('\n')), HasSubstr("rejector_iterations,rejector_score"));
  const std::string flags = rave::test::read_bytes(inliers);
  EXPECT_EQ(flags.substr(0, flags.find('\n')), "stamp,detection,inlier,label");
  // One row per detection of the excerpt (10,638) plus the header.
  EXPECT_EQ(std::count(flags.begin(), flags.end(), '\n'), 10639);
}

TEST(Cli, HelpAndUsageErrors) {
  for (const char* command : {"estimate", "eval", "plugins"}) {
    const CommandResult help = run(std::string(command) + " --help");
    EXPECT_EQ(help.exit_code, 0) << command;
    EXPECT_THAT(help.output, HasSubstr("usage: rave " + std::string(command)));
  }
  EXPECT_EQ(run("estimate --config").exit_code, 2);
  EXPECT_EQ(run("frobnicate").exit_code, 2);
  const CommandResult plugins = run("plugins");
  EXPECT_EQ(plugins.exit_code, 0);
  EXPECT_THAT(plugins.output, HasSubstr("ransac"));
  EXPECT_THAT(plugins.output, HasSubstr("rejector"));
}

// A numeric option is the whole of its value (rave/io/number_parse.hpp): "0.1x" or "-1" is a
// usage error naming the option and the value, not 0.1 or 4294967295 s.
TEST(Cli, NumericOptionsAreWholeNumbersOrAnErrorNamingThem) {
  const std::string rig =
      std::string(RAVE_TEST_DATA_DIR) + "/radarscenes_108_rig_excerpt/radars.toml";
  const std::filesystem::path out = scratch("numeric_options_body.csv");
  const struct {
    std::string arguments, message;
  } cases[] = {
      {"plugin-check --tolerance 0.1x lib.so",
       "--tolerance: expected a velocity error > 0 [m/s], found '0.1x'"},
      {"plugin-check --timeout -1 lib.so", "--timeout: expected whole seconds > 0, found '-1'"},
      {"experiment x.toml --out " + scratch("numeric_options_experiment").string() +
           " --threads 2x",
       "--threads: expected 1 to 256, found '2x'"},
      {"estimate --config " + kDefault + " --rig " + rig + " --out " + out.string() +
           " --window 0.04s",
       "--window: expected seconds >= 0, found '0.04s'"},
  };
  for (const auto& c : cases) {
    const CommandResult r = run(c.arguments);
    EXPECT_EQ(r.exit_code, 2) << c.arguments << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.message)) << c.arguments;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}

// Why scans failed is in the summary, not only in --stats' column: the SNR-weighted pipeline on
// the excerpt, whose detections carry RCS but no SNR, fails every scan for that one reason.
TEST(Cli, EstimateSummaryGivesTheReasonsScansFailed) {
  const CommandResult r =
      run("estimate --config " + std::string(RAVE_SOURCE_DIR) + "/configs/paper/ransac_wls.toml" +
          " --scans " + kExcerpt + " --out " + scratch("wls_no_snr.csv").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("0 ok, 0 zero_velocity, 0 rejected, 80 failed"));
  EXPECT_THAT(r.output, HasSubstr("rave estimate: 80 failed: solver 'ls': invalid data: weights = "
                                  "\"snr\" but the detections carry no SNR"));
}

// A rig whose radar folder is missing names the rig and the radar, not only the path.
TEST(Cli, RigWithAMissingFolderNamesTheRigAndTheRadar) {
  const std::string excerpt = std::string(RAVE_TEST_DATA_DIR) + "/nuscenes_0061_rig_excerpt";
  std::string rig = rave::test::read_bytes(excerpt + "/radars.toml");
  rig.replace(rig.find("folder = \"front\""), 16, "folder = \"" + excerpt + "/front\"");
  rig.replace(rig.find("folder = \"left\""), 15, "folder = \"nosuch\"");
  const auto file = scratch("missing_folder_radars.toml");
  rave::test::write_bytes(file, rig);
  const auto out = scratch("missing_folder_body.csv");
  const CommandResult r =
      run("estimate --config " + kDefault + " --rig " + file.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(file.string() + ": radar 'left': expected its folder " +
                                  (file.parent_path() / "nosuch").string() +
                                  " (relative to the rig file), found none"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

// --calibrate-yaw names every radar with what it found. The excerpt's radars have fewer usable
// scans (15-16) than the estimate needs (20), so each yaw stays as configured and the body
// motion is that of the run without the flag, byte for byte.
TEST(Cli, RigEstimateCalibratingTheYawsReportsEachRadar) {
  const std::string rig =
      std::string(RAVE_TEST_DATA_DIR) + "/nuscenes_0061_rig_excerpt/radars.toml";
  const auto plain = scratch("body_plain.csv"), calibrated = scratch("body_calibrated.csv");
  const CommandResult without =
      run("estimate --config " + kDefault + " --rig " + rig + " --out " + plain.string());
  ASSERT_EQ(without.exit_code, 0) << without.output;
  const CommandResult with = run("estimate --config " + kDefault + " --rig " + rig + " --out " +
                                 calibrated.string() + " --calibrate-yaw");
  ASSERT_EQ(with.exit_code, 0) << with.output;
  EXPECT_THAT(with.output, HasSubstr("front: mounting yaw not estimated (15 usable scans)"));
  EXPECT_THAT(with.output, HasSubstr("left: mounting yaw not estimated (16 usable scans)"));
  EXPECT_THAT(without.output, ::testing::Not(HasSubstr("mounting yaw")));
  EXPECT_EQ(rave::test::read_bytes(calibrated), rave::test::read_bytes(plain));
  EXPECT_THAT(with.output, HasSubstr("track angle not estimated (no radar's yaw was)"));
}

// --identify-noise prints what it found. The excerpt (1.6 s of two radars) is too short to
// identify from (36 estimates, fewer than kMinNoiseMeasurements): it says so and fuses with the
// configured noise, byte for byte the plain filter fusion. (The identification itself is
// fusion_test's, on a drive of known noise.) It serves the filter fusion only, and a refusal
// writes nothing.
TEST(Cli, RigEstimateIdentifiesTheFilterNoiseAndRefusesItForOtherFusions) {
  const std::string rig =
      std::string(RAVE_TEST_DATA_DIR) + "/nuscenes_0061_rig_excerpt/radars.toml";
  const auto plain = scratch("body_filter_plain.csv"), identified = scratch("body_identified.csv");
  const std::string filter = "estimate --config " + kDefault + " --rig " + rig + " --fusion filter";
  ASSERT_EQ(run(filter + " --out " + plain.string()).exit_code, 0);
  const CommandResult with = run(filter + " --out " + identified.string() + " --identify-noise");
  ASSERT_EQ(with.exit_code, 0) << with.output;
  EXPECT_THAT(with.output,
              HasSubstr("filter noise not identified: 36 radar estimates met a determined "
                        "prediction, fewer than 50; the configured noise is kept"));
  EXPECT_EQ(rave::test::read_bytes(identified), rave::test::read_bytes(plain));

  const auto refused = scratch("body_identify_refused.csv");
  const CommandResult detections = run("estimate --config " + kDefault + " --rig " + rig +
                                       " --out " + refused.string() + " --identify-noise");
  EXPECT_EQ(detections.exit_code, 2);
  EXPECT_THAT(detections.output,
              HasSubstr("--identify-noise: the filter fusion only, found --fusion detections"));
  EXPECT_FALSE(std::filesystem::exists(refused));
}

// --gyro changes the fused yaw rate (the gyro is a measurement in the fusion's filter); the naive
// fusion refuses it, and a bad --track-angle-sigma is refused by name. Neither writes the output.
TEST(Cli, RigEstimateTakesAGyroAndRefusesItForNaive) {
  const std::string excerpt = std::string(RAVE_TEST_DATA_DIR) + "/nuscenes_0061_rig_excerpt";
  const std::string rig = excerpt + "/radars.toml";
  const auto plain = scratch("body_no_gyro.csv"), with_gyro = scratch("body_gyro.csv");
  const std::string gyro = (scratch("excerpt_gyro.csv")).string();
  // The truth's yaw rate as the gyro.
  std::string text = "stamp,gyro_z\n";
  for (const auto& v : rave::motion::read_vehicle_csv(excerpt + "/vehicle.csv")) {
    text += std::to_string(v.pose.stamp) + "," + std::to_string(v.yaw_rate) + "\n";
  }
  rave::test::write_bytes(gyro, text);
  ASSERT_EQ(
      run("estimate --config " + kDefault + " --rig " + rig + " --out " + plain.string()).exit_code,
      0);
  const CommandResult fused = run("estimate --config " + kDefault + " --rig " + rig + " --out " +
                                  with_gyro.string() + " --gyro " + gyro);
  ASSERT_EQ(fused.exit_code, 0) << fused.output;
  EXPECT_NE(rave::test::read_bytes(with_gyro), rave::test::read_bytes(plain));

  const auto refused = scratch("body_refused.csv");
  const CommandResult naive = run("estimate --config " + kDefault + " --rig " + rig + " --out " +
                                  refused.string() + " --fusion naive --gyro " + gyro);
  EXPECT_EQ(naive.exit_code, 2);
  EXPECT_THAT(naive.output, HasSubstr("--gyro: the naive fusion takes no gyro"));
  const CommandResult sigma = run("estimate --config " + kDefault + " --rig " + rig + " --out " +
                                  refused.string() + " --calibrate-yaw --track-angle-sigma nan");
  EXPECT_EQ(sigma.exit_code, 2);
  EXPECT_THAT(sigma.output,
              HasSubstr("--track-angle-sigma: expected degrees >= 0 (or inf), found 'nan'"));
  EXPECT_FALSE(std::filesystem::exists(refused));
}

// One radar's estimates (stamped by the radar's clock, `rave estimate --scans`) dead-reckoned
// through its mounting start on the car's clock: with the rig's time_offset added.
TEST(Cli, OdometryOfOneRadarPutsItsEstimatesOnTheCarsClock) {
  const std::string excerpt = std::string(RAVE_TEST_DATA_DIR) + "/nuscenes_0061_rig_excerpt";
  const auto estimates = scratch("front_estimates.csv");
  const CommandResult estimated = run("estimate --quiet --config " + kDefault + " --scans " +
                                      excerpt + "/front --out " + estimates.string());
  ASSERT_EQ(estimated.exit_code, 0) << estimated.output;
  std::string rig = rave::test::read_bytes(excerpt + "/radars.toml");
  rig.replace(rig.find("folder = \"front\""), 16, "folder = \"front\"\ntime_offset = -0.25");
  const auto late = scratch("late_radars.toml");
  rave::test::write_bytes(late, rig);
  const auto first_stamp = [&](const std::string& rig_file, const std::string& name) {
    const auto tum = scratch(name);
    const CommandResult r = run("odometry --quiet --radar-estimates " + estimates.string() +
                                " --rig " + rig_file + " --radar front --out " + tum.string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    std::istringstream lines(rave::test::read_bytes(tum));
    std::string line;
    while (std::getline(lines, line) && line.rfind('#', 0) == 0) {
    }
    return std::stod(line);
  };
  EXPECT_NEAR(first_stamp(late.string(), "late.tum"),
              first_stamp(excerpt + "/radars.toml", "given.tum") - 0.25, 1e-6);
  // The same file given as body motion is refused with the options that take it.
  const CommandResult as_body = run("odometry --quiet --estimates " + estimates.string() +
                                    " --out " + scratch("as_body.tum").string());
  EXPECT_EQ(as_body.exit_code, 1) << as_body.output;
  EXPECT_THAT(as_body.output, HasSubstr("found one radar's estimates (no wz)"));
  EXPECT_THAT(as_body.output, HasSubstr("--radar-estimates FILE --rig RIG.toml --radar NAME"));
  EXPECT_FALSE(std::filesystem::exists(scratch("as_body.tum")));
}

// A gyro of another drive's clock gives the yaw of no step: refused by name, no trajectory.
TEST(Cli, OdometryRefusesAGyroThatDoesNotSpanTheMotion) {
  const std::string vehicle =
      std::string(RAVE_TEST_DATA_DIR) + "/nuscenes_0061_rig_excerpt/vehicle.csv";
  const auto gyro = scratch("far_imu.csv"), tum = scratch("far_gyro.tum");
  rave::test::write_bytes(gyro, "stamp,gyro_z\n1000.0,0.1\n1001.0,0.1\n");
  const CommandResult r = run("odometry --truth-vehicle " + vehicle + " --gyro " + gyro.string() +
                              " --out " + tum.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(gyro.string() + ": expected gyro samples over ["));
  EXPECT_THAT(r.output, HasSubstr("found [1000.000, 1001.000] s"));
  EXPECT_FALSE(std::filesystem::exists(tum));
}

// The same gyro given to rave estimate --rig: refused before any radar is estimated.
TEST(Cli, RigEstimateRefusesAGyroThatDoesNotSpanTheScans) {
  const std::string rig =
      std::string(RAVE_TEST_DATA_DIR) + "/nuscenes_0061_rig_excerpt/radars.toml";
  const auto gyro = scratch("far_imu_rig.csv"), body = scratch("far_gyro_body.csv");
  rave::test::write_bytes(gyro, "stamp,gyro_z\n1000.0,0.1\n1001.0,0.1\n");
  const CommandResult r =
      run("estimate --config " + kDefault + " --rig " + rig + " --fusion filter --gyro " +
          gyro.string() + " --out " + body.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(gyro.string() + ": expected gyro samples over ["));
  EXPECT_FALSE(std::filesystem::exists(body));
}

// A BODY.csv with no usable step has nothing to integrate: refused naming the file.
TEST(Cli, OdometryOfNoUsableStepNamesTheFile) {
  const auto body = scratch("header_only_body.csv"), tum = scratch("header_only.tum");
  rave::test::write_bytes(body, "stamp,vx,vy,vz,wx,wy,wz,status\n");
  const CommandResult r = run("odometry --estimates " + body.string() + " --out " + tum.string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(body.string() +
                                  ": expected at least one usable body-motion step to integrate, "
                                  "found none of 0"));
  EXPECT_FALSE(std::filesystem::exists(tum));
}

// An experiment of [[rig]]s alone: the odometry table, its files and plots and no cells (no
// results.*); sharding it is refused, since the table is not sharded.
TEST(Cli, ExperimentWithARigWritesTheOdometryTable) {
  const std::string rig = std::string(RAVE_TEST_DATA_DIR) + "/nuscenes_0061_rig_excerpt";
  const auto file = scratch("odometry_experiment.toml"), out = scratch("odometry_out");
  rave::test::write_bytes(file, "[[pipeline]]\nname = \"default\"\nconfig = \"" + kDefault +
                                    "\"\n[[rig]]\nname = \"n61\"\npath = \"" + rig +
                                    "/radars.toml\"\ntruth = \"" + rig + "/vehicle.csv\"\n");
  const CommandResult ok = run("experiment " + file.string() + " --out " + out.string());
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("4 odometry runs on 1 rigs"));
  EXPECT_THAT(rave::test::read_bytes(out / "odometry.md"),
              HasSubstr("| default | fused (detections) |"));
  EXPECT_TRUE(std::filesystem::exists(out / "odometry" / "default__n61__left_noslip.tum"));
  EXPECT_FALSE(std::filesystem::exists(out / "results.csv"));
  // --plots: the top view of the rig's trajectories (python3-matplotlib, installed by
  // tools/install-dependencies.sh), without a results.json to draw from.
  const CommandResult plots =
      run("experiment " + file.string() + " --out " + out.string() + " --plots");
  ASSERT_EQ(plots.exit_code, 0) << plots.output;
  EXPECT_GT(std::filesystem::file_size(out / "plots" / "trajectory_n61.png"), 10000u);
  const CommandResult sharded =
      run("experiment " + file.string() + " --out " + out.string() + "_s --shard 1/2");
  EXPECT_NE(sharded.exit_code, 0);
  EXPECT_THAT(sharded.output, HasSubstr("has [[rig]]s, whose odometry table is not sharded"));
}
