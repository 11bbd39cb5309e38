#include "rave/experiment/odometry.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>
#include <string_view>

#include "rave/error.hpp"
#include "rave/eval.hpp"
#include "rave/experiment/reports.hpp"
#include "rave/io/atomic_file.hpp"
#include "rave/io/csv.hpp"
#include "rave/io/estimates_csv.hpp"
#include "rave/io/number_format.hpp"
#include "rave/motion/dead_reckoning.hpp"
#include "rave/motion/rig_estimator.hpp"
#include "rave/seconds_since.hpp"

namespace rave::experiment {

namespace {

// One row: the body motion integrated (the yaw from the gyro when given) and scored. The body
// motion's own score (score_body_motion, with its clock-offset search) is the caller's: the rows
// of one fused motion with different headings share it.
OdometryRun scored(std::string rig, const PipelineSpec* pipeline, std::string variant,
                   std::string motion, std::span<const motion::BodyEstimate> body,
                   const BodyMotionScore& body_score, std::span<const motion::GyroSample> gyro,
                   std::span<const motion::VehicleSample> truth) {
  OdometryRun run;
  run.rig = std::move(rig);
  run.pipeline = pipeline != nullptr ? pipeline->name : "";
  run.label = pipeline != nullptr ? pipeline->label : "truth";
  run.variant = std::move(variant);
  run.motion = std::move(motion);
  run.yaw_from_gyro = !gyro.empty();
  run.poses = motion::integrate(body, gyro, motion::Integration::euler);
  run.trajectory = score_trajectory(run.poses, truth);
  run.body = body_score;
  if (run.yaw_from_gyro) run.body.yaw_rate_rmse = NAN;
  run.speed_errors = speed_errors(body, truth);
  return run;
}

// Each fused row of one pipeline on one rig (runs[first..]) against its best single radar with
// the truth's yaw rate, against each reference, when the rows have one.
void compare_with_best_single(std::span<OdometryRun> runs) {
  const OdometryRun *column = nullptr, *poses = nullptr;
  const auto keep_lower = [](const OdometryRun*& best, const OdometryRun& r,
                             double BodyMotionScore::*rmse) {
    if (std::isfinite(r.body.*rmse) && (best == nullptr || r.body.*rmse < best->body.*rmse)) {
      best = &r;
    }
  };
  for (const OdometryRun& r : runs) {
    if (!r.oracle || r.variant.starts_with("fused")) continue;
    keep_lower(column, r, &BodyMotionScore::speed_rmse);
    keep_lower(poses, r, &BodyMotionScore::pose_speed_rmse);
  }
  for (OdometryRun& r : runs) {
    if (r.oracle || !r.variant.starts_with("fused")) continue;
    if (column != nullptr) {
      r.best_single_column = column->motion;
      r.speed_vs_best_single =
          compare_speed(r.speed_errors, column->speed_errors, &SpeedError::column);
    }
    if (poses != nullptr) {
      r.best_single_poses = poses->motion;
      r.pose_speed_vs_best_single =
          compare_speed(r.speed_errors, poses->speed_errors, &SpeedError::poses);
    }
  }
}

// The rig's yaw rate from the truth, as a gyro: the oracle rows' heading.
std::vector<motion::GyroSample> truth_gyro(std::span<const motion::VehicleSample> truth) {
  std::vector<motion::GyroSample> gyro;
  gyro.reserve(truth.size());
  for (const motion::VehicleSample& s : truth) gyro.push_back({s.pose.stamp, s.yaw_rate});
  return gyro;
}

// Each radar alone: its pipeline's estimates moved to the car origin through its mounting, with
// the rig's gyro or without slip; with an `oracle` (truth_gyro, for [odometry] truth_yaw) also
// with the truth's yaw rate (the "best single radar with the true yaw rate").
void add_single_radars(const RigSpec& spec, const Rig& rig, const motion::RigScans& scans,
                       const PipelineSpec& pipeline, const PluginRegistry& registry,
                       std::span<const motion::GyroSample> gyro,
                       std::span<const motion::GyroSample> oracle,
                       std::span<const motion::VehicleSample> truth, OdometryResult& out) {
  const auto start = std::chrono::steady_clock::now();
  const auto estimates = motion::estimate_radars(pipeline.config, registry, scans);
  const double seconds = seconds_since(start);
  std::size_t total_scans = 0;
  for (const std::vector<Scan>& radar : scans.scans) total_scans += radar.size();
  for (std::size_t r = 0; r < rig.radars.size(); ++r) {
    const RadarMount& mount = rig.radars[r];
    if (!mount.planar()) {
      out.notes.push_back(spec.name + ": radar '" + mount.name +
                          "' left out of the single-radar rows: its mounting is not planar");
      continue;
    }
    std::vector<io::EstimateRow> rows;
    rows.reserve(estimates[r].size());
    for (const ScanEstimate& e : estimates[r]) rows.push_back(io::estimate_row(e));
    const auto add = [&](const std::string& suffix, const std::string& what,
                         std::span<const motion::GyroSample> heading) {
      const auto body = motion::body_from_radar_estimates(mount, rows, heading);
      OdometryRun run = scored(spec.name, &pipeline, mount.name + suffix, mount.name + what, body,
                               score_body_motion(body, truth), heading, truth);
      run.no_slip = heading.empty();
      if (run.no_slip) run.body.lateral_rmse = NAN;  // vy = 0 by assumption, not measured
      run.oracle = suffix == "_truthyaw";
      // The pipelines' time is shared out by scans: each radar's pipeline ran on its own scans.
      run.seconds = seconds * static_cast<double>(scans.scans[r].size()) /
                    static_cast<double>(std::max<std::size_t>(1, total_scans));
      out.runs.push_back(std::move(run));
    };
    if (gyro.empty()) {
      add("_noslip", ", no slip", {});
    } else {
      add("_gyro", " + gyro", gyro);
    }
    if (!oracle.empty()) add("_truthyaw", " + the truth's yaw rate", oracle);
  }
}

// How a rig is fused for one row: the method, its noise identified first or not (the filter
// fusion), the mounting yaws calibrated first or not, the heading aid on or off.
struct FusedVariant {
  motion::FusionMethod method = motion::FusionMethod::detections;
  bool identified = false;
  bool calibrated = false;
  bool aided = true;
};

// The fused rows the table asks for, in the order of its tables: per fusion method, the noise
// identified (the filter fusion only), then the mounting yaws calibrated, then without the
// heading aid, each only when asked for.
std::vector<FusedVariant> fused_variants(const OdometrySpec& table) {
  std::vector<FusedVariant> out;
  for (const motion::FusionMethod method : table.fusions) {
    const bool identifiable = table.identify_noise && method == motion::FusionMethod::filter;
    for (const bool identified : {false, true}) {
      if (identified && !identifiable) continue;
      for (const bool calibrated : {false, true}) {
        if (calibrated && !table.calibrate_yaw) continue;
        for (const bool aided : {true, false}) {
          if (aided || table.unaided) out.push_back({method, identified, calibrated, aided});
        }
      }
    }
  }
  return out;
}

// The rig fused as `how` says: its row; fused again with the rig's gyro in the fusion (not for
// naive) its second; with the truth's yaw rate as the heading (a non-empty `oracle`) its third.
void add_fused(const RigSpec& spec, const Rig& rig, const motion::RigScans& scans,
               const PipelineSpec& pipeline, const FusedVariant& how,
               std::span<const motion::GyroSample> oracle, const PluginRegistry& registry,
               std::span<const motion::GyroSample> gyro,
               std::span<const motion::VehicleSample> truth, OdometryResult& out) {
  motion::RigEstimateOptions options;
  options.fusion = how.method;
  options.identify_noise = how.identified;
  options.calibrate_yaw = how.calibrated;
  options.heading_aid = how.aided;
  const std::string name = motion::fusion_method_name(how.method);
  const std::string variant = "fused_" + name + (how.identified ? "_identified" : "") +
                              (how.calibrated ? "_calibrated" : "") + (how.aided ? "" : "_unaided");
  const std::string motion = "fused (" + name + (how.identified ? ", noise identified" : "") +
                             (how.calibrated ? ", mounting yaws calibrated" : "") +
                             (how.aided ? "" : ", no heading aid") + ")";
  const auto start = std::chrono::steady_clock::now();
  motion::RigEstimateReport report;
  std::vector<motion::BodyEstimate> body =
      motion::estimate_rig(pipeline.config, registry, rig, scans, options, &report);
  const double seconds = seconds_since(start);
  // An unaided row follows the aided row of the same variant, whose calibration (the heading aid
  // comes after it) found the same errors: they are noted once.
  const std::string where = spec.name + ": " + pipeline.name + ", " + name +
                            (how.identified ? " (noise identified)" : "") + ": ";
  if (how.aided && how.calibrated) {
    for (const motion::MountingYawError& e : report.calibration.radars)
      out.notes.push_back(where + e.radar + ": " + describe(e));
    out.notes.push_back(where + describe(report.calibration));
  }
  if (how.aided && report.noise) {
    out.notes.push_back(where + (how.calibrated ? "calibrated rig: " : "") +
                        describe(*report.noise));
  }
  const std::size_t fused_row = out.runs.size();
  const BodyMotionScore body_score = score_body_motion(body, truth);
  const auto add = [&](const std::string& suffix, const std::string& what,
                       std::span<const motion::GyroSample> heading) {
    out.runs.push_back(scored(spec.name, &pipeline, variant + suffix, motion + what, body,
                              body_score, heading, truth));
    out.runs.back().seconds = seconds;
    out.runs.back().oracle = suffix == "_truthyaw";
  };
  add("", "", {});
  // With the gyro the rig is fused again, the gyro measuring wz in the fusion's filter; the
  // heading is the fused (and aided) yaw rate's. The naive fusion has no filter to take it.
  if (!gyro.empty() && motion::takes_gyro(how.method)) {
    options.gyro.samples = gyro;
    const auto gyro_start = std::chrono::steady_clock::now();
    std::vector<motion::BodyEstimate> with_gyro =
        motion::estimate_rig(pipeline.config, registry, rig, scans, options);
    out.runs.push_back(scored(spec.name, &pipeline, variant + "_gyro", motion + " + gyro",
                              with_gyro, score_body_motion(with_gyro, truth), {}, truth));
    out.runs.back().seconds = seconds_since(gyro_start);
    out.runs.back().body_motion = std::move(with_gyro);
  }
  if (!oracle.empty()) add("_truthyaw", " + the truth's yaw rate", oracle);
  out.runs[fused_row].body_motion = std::move(body);  // written once, with the fused row
}

void run_rig(const Experiment& experiment, const RigSpec& spec, const PluginRegistry& registry,
             OdometryResult& out) {
  Rig rig = load_rig(spec.rig);
  for (RadarMount& mount : rig.radars) mount.time_offset += spec.time_offset;
  const std::vector<motion::VehicleSample> truth = motion::read_vehicle_csv(spec.truth);
  std::vector<motion::GyroSample> gyro;
  if (!spec.gyro.empty()) {
    gyro = motion::read_gyro_csv(spec.gyro);
    if (!truth.empty()) {
      motion::check_gyro_span(gyro, truth.front().pose.stamp, truth.back().pose.stamp,
                              spec.gyro.string());
    }
  }
  const motion::RigScans scans = motion::read_rig_scans(rig);
  for (const std::string& note : scans.notes) out.notes.push_back(spec.name + ": " + note);

  auto& poses = out.truth_poses.emplace_back();
  for (const motion::VehicleSample& s : truth) poses.push_back(s.pose);
  const auto floor = motion::body_from_vehicle(truth);
  out.runs.push_back(scored(spec.name, nullptr, "floor", "speed + yaw rate (the floor)", floor,
                            score_body_motion(floor, truth), {}, truth));
  const OdometrySpec& table = experiment.odometry;
  // The truth's yaw rate as a gyro, for the oracle rows; built once per rig.
  const std::vector<motion::GyroSample> oracle =
      table.truth_yaw ? truth_gyro(truth) : std::vector<motion::GyroSample>{};
  const std::vector<FusedVariant> variants = fused_variants(table);
  for (std::size_t p : table.pipelines) {
    const PipelineSpec& pipeline = experiment.pipelines[p];
    const std::size_t first_row = out.runs.size();
    for (const FusedVariant& how : variants) {
      add_fused(spec, rig, scans, pipeline, how, oracle, registry, gyro, truth, out);
    }
    if (table.single_radars) {
      add_single_radars(spec, rig, scans, pipeline, registry, gyro, oracle, truth, out);
    }
    compare_with_best_single(std::span(out.runs).subspan(first_row));
  }
}

}  // namespace

OdometryResult run_odometry(const Experiment& experiment, const PluginRegistry& registry) {
  OdometryResult out;
  for (const RigSpec& spec : experiment.rigs) run_rig(experiment, spec, registry, out);
  return out;
}

namespace {

// The error columns of the tables, with the value each run gives.
struct Column {
  const char* header;  // Markdown
  const char* csv;     // odometry.csv
  const char* format;
  double (*value)(const OdometryRun&);
  bool error;  // lower is better: the best estimated value in bold
};

// The run's RPE over `length` metres; nullptr when it was not scored.
const SegmentError* segment_of(const OdometryRun& r, double length) {
  for (const SegmentError& s : r.trajectory.rpe) {
    if (s.length == length) return &s;
  }
  return nullptr;
}

double segment(const OdometryRun& r, double length, bool rotation) {
  const SegmentError* s = segment_of(r, length);
  return s == nullptr ? NAN : rotation ? s->r_rel : s->t_rel;
}

const Column kColumns[] = {
    {"yaw-rate RMSE [rad/s]", "yaw_rate_rmse", "%.4f",
     [](const OdometryRun& r) { return r.body.yaw_rate_rmse; }, true},
    {"speed RMSE [m/s]", "speed_rmse", "%.3f",
     [](const OdometryRun& r) { return r.body.speed_rmse; }, true},
    {"speed RMSE vs poses [m/s]", "pose_speed_rmse", "%.3f",
     [](const OdometryRun& r) { return r.body.pose_speed_rmse; }, true},
    // Signed, not an error to rank: a scale common to the radars is not observable without truth.
    {"speed scale vs poses [%]", "pose_speed_scale_percent", "%+.2f",
     [](const OdometryRun& r) { return r.body.pose_speed_scale; }, false},
    {"lateral RMSE [m/s]", "lateral_rmse", "%.3f",
     [](const OdometryRun& r) { return r.body.lateral_rmse; }, true},
    {"coverage", "coverage", "%.3f", [](const OdometryRun& r) { return r.body.coverage; }, false},
    {"ATE [m]", "ate_m", "%.2f", [](const OdometryRun& r) { return r.trajectory.ate_rmse; }, true},
    {"t_rel 10 m [%]", "t_rel_10", "%.2f",
     [](const OdometryRun& r) { return segment(r, 10.0, false); }, true},
    {"t_rel 20 m [%]", "t_rel_20", "%.2f",
     [](const OdometryRun& r) { return segment(r, 20.0, false); }, true},
    {"t_rel 50 m [%]", "t_rel_50", "%.2f",
     [](const OdometryRun& r) { return segment(r, 50.0, false); }, true},
    {"t_rel 100 m [%]", "t_rel_100", "%.2f",
     [](const OdometryRun& r) { return segment(r, 100.0, false); }, true},
    {"r_rel 20 m [deg/m]", "r_rel_20", "%.3f",
     [](const OdometryRun& r) { return segment(r, 20.0, true); }, true},
    {"r_rel 50 m [deg/m]", "r_rel_50", "%.3f",
     [](const OdometryRun& r) { return segment(r, 50.0, true); }, true},
    {"drift [%]", "drift", "%.2f", [](const OdometryRun& r) { return r.trajectory.drift; }, true},
    // Not an error: the clock the rows' speed says the radars run on (rave/rig.hpp time_offset).
    {"clock offset [s]", "clock_offset_s", "%+.3f",
     [](const OdometryRun& r) { return r.body.clock_offset; }, false},
};

// The csv's own columns besides kColumns (segment counts show which t_rel are meaningful).
std::size_t segments(const OdometryRun& r, double length) {
  const SegmentError* s = segment_of(r, length);
  return s == nullptr ? 0 : s->segments;
}

// Whether a row takes part in the bold: an estimate, neither the truth's floor nor an oracle.
bool competes(const OdometryRun& r) { return !r.pipeline.empty() && !r.oracle; }

// "-0.0013 (-0.0039 .. +0.0017) against radar3 + ...": a difference, its interval, its radar.
std::string difference_cell(const RmseDifference& d, const std::string& radar) {
  return io::text_number(d.value, "%+.4f") + " (" + io::text_number(d.low, "%+.4f") + " .. " +
         io::text_number(d.high, "%+.4f") + ") against " + radar;
}

// The fused rows' speed against their best single radar (compare_with_best_single); empty
// without such rows.
std::string best_single_table(const std::vector<const OdometryRun*>& rows) {
  std::string text;
  for (const OdometryRun* row : rows) {
    const OdometryRun& r = *row;
    if (r.best_single_column.empty()) continue;
    if (text.empty()) {
      text =
          "Fused speed RMSE minus the best single radar's (with the truth's yaw rate) [m/s], "
          "with the " +
          io::text_number(100.0 * kSpeedBootstrapConfidence, "%.0f") +
          " % interval of a paired moving-block bootstrap over the drive (" +
          io::text_number(kSpeedBootstrapBlockSeconds, "%.0f") +
          " s blocks): the drive tells the two apart only where the interval excludes 0.\n\n"
          "| pipeline | motion | vs the speed column | vs the poses |\n"
          "|---|---|---|---|\n";
    }
    text += "| " + r.label + " | " + r.motion + " | " +
            difference_cell(r.speed_vs_best_single, r.best_single_column) + " | " +
            difference_cell(r.pose_speed_vs_best_single, r.best_single_poses) + " |\n";
  }
  return text.empty() ? text : text + "\n";
}

std::string rig_table(const RigSpec& rig, const std::vector<const OdometryRun*>& rows) {
  std::string header = "| pipeline | motion |", rule = "|---|---|";
  for (const Column& c : kColumns) {
    header += std::string(" ") + c.header + " |";
    rule += "---|";
  }
  std::string text = "## " + rig.name + "\n\n";
  double length = 0.0;
  for (const OdometryRun* r : rows) length = std::max(length, r->trajectory.truth_length);
  text += "Truth path " + io::text_number(length, "%.0f") + " m" +
          (rig.gyro.empty() ? ", no gyro" : ", with a gyro") + ".\n\n" + header + "\n" + rule +
          "\n";
  // The best estimated value per error column (the truth's rows and the gyro's yaw rate aside).
  std::vector<double> best(std::size(kColumns), NAN);
  for (std::size_t k = 0; k < std::size(kColumns); ++k) {
    for (const OdometryRun* r : rows) {
      const double v = kColumns[k].value(*r);
      if (kColumns[k].error && competes(*r) && std::isfinite(v) && !(v >= best[k])) best[k] = v;
    }
  }
  for (const OdometryRun* row : rows) {
    const OdometryRun& r = *row;
    text += "| " + r.label + " | " + r.motion + " |";
    for (std::size_t k = 0; k < std::size(kColumns); ++k) {
      const Column& c = kColumns[k];
      const double v = c.value(r);
      std::string cell = io::text_number(v, c.format);
      if (r.yaw_from_gyro && std::string_view(c.csv) == "yaw_rate_rmse") {
        cell = r.oracle ? "(truth)" : "(gyro)";
      }
      if (r.no_slip && std::string_view(c.csv) == "lateral_rmse") cell = "(no slip)";
      const bool is_best =
          competes(r) && std::isfinite(v) && cell == io::text_number(best[k], c.format);
      text += " " + (is_best ? "**" + cell + "**" : cell) + " |";
    }
    text += "\n";
  }
  return text + "\n" + best_single_table(rows);
}

}  // namespace

std::string odometry_csv(const OdometryResult& result) {
  std::string text = "rig,pipeline,label,variant,motion,yaw_from_gyro,steps,poses";
  for (const Column& c : kColumns) text += std::string(",") + c.csv;
  text +=
      ",segments_20,segments_50,truth_length_m,seconds,best_single,speed_minus_best_single,"
      "speed_minus_best_single_low,speed_minus_best_single_high,best_single_vs_poses,"
      "pose_speed_minus_best_single,pose_speed_minus_best_single_low,"
      "pose_speed_minus_best_single_high,pose_speed_rmse_without_scale\n";
  for (const OdometryRun& r : result.runs) {
    text += io::csv_field(r.rig) + ',' + io::csv_field(r.pipeline) + ',' + io::csv_field(r.label) +
            ',' + io::csv_field(r.variant) + ',' + io::csv_field(r.motion) + ',' +
            (r.yaw_from_gyro ? "true" : "false") + ',' + std::to_string(r.body.rows) + ',' +
            std::to_string(r.trajectory.poses);
    for (const Column& c : kColumns) {
      text += ',' + io::format_number(c.value(r), "%.6g", io::Medium::csv);
    }
    text += ',' + std::to_string(segments(r, 20.0)) + ',' + std::to_string(segments(r, 50.0)) +
            ',' + io::format_number(r.trajectory.truth_length, "%.3f", io::Medium::csv) + ',' +
            io::format_number(r.pipeline.empty() ? NAN : r.seconds, "%.3f", io::Medium::csv) + ',' +
            io::csv_field(r.best_single_column);
    const auto numbers = [](const RmseDifference& x) {
      return ',' + io::format_number(x.value, "%.6g", io::Medium::csv) + ',' +
             io::format_number(x.low, "%.6g", io::Medium::csv) + ',' +
             io::format_number(x.high, "%.6g", io::Medium::csv);
    };
    text += numbers(r.speed_vs_best_single) + ',' + io::csv_field(r.best_single_poses) +
            numbers(r.pose_speed_vs_best_single) + ',' +
            io::format_number(r.body.pose_speed_rmse_without_scale, "%.6g", io::Medium::csv);
    text += '\n';
  }
  return text;
}

std::string odometry_markdown(const Experiment& experiment, const OdometryResult& result) {
  std::string text =
      "# Odometry\n\nEach pipeline's vehicle motion dead-reckoned (Euler, from the origin) and "
      "scored against the rig's vehicle.csv: ATE after an SE(2) alignment, RPE t_rel / r_rel over "
      "distance segments along the truth (KITTI), the end-point drift in % of the path "
      "(docs/vehicle-motion.md). The best estimated value of each error column is in bold; the "
      "truth row integrates the truth's own speed and yaw rate (the floor), and rows \"+ the "
      "truth's yaw rate\" are oracles, never in bold.\n\n";
  for (const RigSpec& rig : experiment.rigs) {
    std::vector<const OdometryRun*> rows;
    for (const OdometryRun& r : result.runs) {
      if (r.rig == rig.name) rows.push_back(&r);
    }
    text += rig_table(rig, rows);
  }
  return text;
}

std::string odometry_file_stem(const OdometryRun& run) {
  return file_name((run.pipeline.empty() ? std::string("truth") : run.pipeline) + "__" + run.rig +
                   "__" + run.variant);
}

void write_odometry(const std::filesystem::path& dir, const Experiment& experiment,
                    const OdometryResult& result) {
  const std::filesystem::path folder = dir / "odometry";
  io::make_output_folder(folder);
  for (std::size_t k = 0; k < experiment.rigs.size() && k < result.truth_poses.size(); ++k) {
    motion::write_tum(folder / (file_name(experiment.rigs[k].name) + "__truth_poses.tum"),
                      result.truth_poses[k]);
  }
  for (const OdometryRun& run : result.runs) {
    const std::string stem = odometry_file_stem(run);
    motion::write_tum(folder / (stem + ".tum"), run.poses);
    if (!run.body_motion.empty()) {
      motion::write_body_csv(folder / (stem + ".body.csv"), run.body_motion);
    }
  }
  write_file(dir / "odometry.csv", odometry_csv(result));
  write_file(dir / "odometry.md", odometry_markdown(experiment, result));
}

}  // namespace rave::experiment
