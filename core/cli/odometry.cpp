// rave odometry: dead reckoning of the vehicle's motion into a TUM trajectory.
#include <cstdio>

#include "args.hpp"
#include "rave/eval/trajectory.hpp"
#include "rave/io/estimates_csv.hpp"
#include "rave/motion/body_csv.hpp"
#include "rave/motion/dead_reckoning.hpp"
#include "rave/motion/trajectory_io.hpp"
#include "rave/rig.hpp"

namespace rave::cli {

namespace {
constexpr const char* kOdometryUsage =
    "usage: rave odometry (--estimates BODY.csv | --radar-estimates EST.csv --rig RIG.toml\n"
    "                      --radar NAME | --truth-vehicle vehicle.csv) [--gyro imu.csv]\n"
    "                     --out TRAJ.tum\n"
    "\n"
    "Integrates the vehicle's planar motion into a trajectory that starts at the origin, one\n"
    "pose per usable step, in the TUM format (stamp x y z qx qy qz qw) that evo reads. The\n"
    "heading comes from the estimated yaw rate, or from the gyro when given.\n"
    "\n"
    "  --estimates FILE        body motion (rave estimate --rig)\n"
    "  --radar-estimates FILE  one radar's estimates (rave estimate), moved to the car origin\n"
    "                          with its mounting: the yaw rate from --gyro, or without a gyro\n"
    "                          from the assumption that the car does not slide sideways\n"
    "  --rig FILE, --radar NAME  that radar's rig and name\n"
    "  --truth-vehicle FILE    the truth's own speed and yaw rate (vehicle.csv): the floor of\n"
    "                          dead reckoning against the truth's poses\n"
    "  --integration RULE      euler (default; the issue's protocol) or midpoint\n"
    "  --gyro FILE             stamp,gyro_z[,...] (imu.csv): the yaw rate [rad/s]\n"
    "  --out FILE              the TUM trajectory to write\n";

// The one option that gives the body motion; a usage error unless exactly one is given.
std::string body_motion_option(const Args& args) {
  const int inputs =
      args.has("--estimates") + args.has("--radar-estimates") + args.has("--truth-vehicle");
  if (inputs != 1) {
    throw UsageError("give exactly one of --estimates, --radar-estimates, --truth-vehicle");
  }
  if (args.has("--estimates")) return "--estimates";
  return args.has("--truth-vehicle") ? "--truth-vehicle" : "--radar-estimates";
}

std::vector<motion::BodyEstimate> read_body_motion(const Args& args,
                                                   const std::vector<motion::GyroSample>& gyro) {
  const std::string option = body_motion_option(args);
  const std::string file = args.value(option);
  if (option == "--estimates") return motion::read_body_csv(file);
  if (option == "--truth-vehicle") return motion::body_from_vehicle(motion::read_vehicle_csv(file));
  const Rig rig = load_rig(args.require("--rig"));
  const RadarMount& mount = rig.radar(args.require("--radar"));
  if (!mount.planar()) {
    throw InputError(rig.file.string() + ": radar '" + mount.name +
                     "': expected a planar mounting (roll = pitch = 0) for planar odometry");
  }
  auto rows = io::read_estimates_csv(file);
  // `rave estimate --scans` stamps with the radar's clock; the gyro's is the car's.
  for (io::EstimateRow& row : rows) row.stamp += mount.time_offset;
  return motion::body_from_radar_estimates(mount, rows, gyro);
}

}  // namespace

int run_odometry(int argc, char** argv) {
  const Args args(argc, argv, 2,
                  {"--estimates", "--radar-estimates", "--rig", "--radar", "--truth-vehicle",
                   "--gyro", "--out", "--integration"},
                  {"--quiet"});
  if (args.print_help(kOdometryUsage)) return 0;
  args.refuse_positional();
  const std::string out_path = args.require("--out");
  std::vector<motion::GyroSample> gyro;
  if (args.has("--gyro")) gyro = motion::read_gyro_csv(args.value("--gyro"));
  const auto body = read_body_motion(args, gyro);
  if (!gyro.empty()) motion::check_gyro_span(gyro, body, args.value("--gyro"));
  const std::string rule = args.value("--integration", "euler");
  if (rule != "euler" && rule != "midpoint") {
    throw UsageError("--integration: expected euler or midpoint, found '" + rule + "'");
  }
  const auto poses = motion::integrate(
      body, gyro, rule == "euler" ? motion::Integration::euler : motion::Integration::midpoint);
  if (poses.empty()) {
    throw InputError(
        args.value(body_motion_option(args)) +
        ": expected at least one usable body-motion step to integrate, found none of " +
        std::to_string(body.size()));
  }
  motion::write_tum(out_path, poses);
  if (!args.flag("--quiet")) {
    std::fprintf(stderr, "rave odometry: %zu poses from %zu steps%s -> %s\n", poses.size(),
                 body.size(), gyro.empty() ? "" : " (yaw from the gyro)", out_path.c_str());
  }
  return 0;
}

// rave eval --truth-vehicle: a trajectory or a body-motion file against vehicle.csv.
int run_vehicle_eval(const Args& args) {
  const auto truth = motion::read_vehicle_csv(args.require("--truth-vehicle"));
  const bool json = args.flag("--json");
  if (args.has("--trajectory") == args.has("--estimates")) {
    throw UsageError("--truth-vehicle scores either --trajectory TRAJ.tum or --estimates BODY.csv");
  }
  std::string text;
  if (args.has("--trajectory")) {
    const TrajectoryScore score =
        score_trajectory(motion::read_tum(args.value("--trajectory")), truth);
    text = json ? format_trajectory_json(score) : format_trajectory_table(score);
  } else {
    const BodyMotionScore score =
        score_body_motion(motion::read_body_csv(args.value("--estimates")), truth);
    text = json ? format_body_motion_json(score) : format_body_motion_table(score);
  }
  std::fputs(text.c_str(), stdout);
  return 0;
}

}  // namespace rave::cli
