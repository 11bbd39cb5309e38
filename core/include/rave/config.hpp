// rave/config.hpp - the pipeline configuration, read from TOML.
//
// Every threshold of the pipeline is here with the RAVE paper's value as its default
// (Stironja et al., "RAVE: A Framework for Radar Ego-Velocity Estimation"). load_config() refuses
// an unknown key, a wrong type or a value out of range with a message naming the file, the line,
// the key and what is allowed. The plugin tables ([rejector], [solver]) are passed on to the
// plugin as typed key/value pairs; the plugin checks them and the host adds the line.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "rave/plugin.h"

namespace rave {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Which detections enter the estimation at all.
struct GateOptions {
  double min_range = 0.0;           // [m]
  double max_range = kInfinity;     // [m]
  double max_azimuth_deg = 180.0;   // |atan2(y, x)| limit
  double max_elevation_deg = 90.0;  // |atan2(z, hypot(x, y))| limit
  double min_snr = -kInfinity;      // [dB]; ignored when the scan carries no SNR
};

// Standing still: median |doppler| below max_median_doppler and at most max_moving_fraction of
// the detections above it (paper, Sec. III-B).
struct ZeroVelocityOptions {
  bool enabled = true;
  double max_median_doppler = 0.05;  // [m/s]
  double max_moving_fraction = 0.25;
  double sigma = 0.01;  // [m/s], reported covariance sigma^2 I of a standstill
  // Beyond the paper: a scan is not declared standing still while the last accepted speed is
  // above this (a side radar on a fast car that sees mostly its own car). Infinity = off.
  double max_prior_speed = kInfinity;  // [m/s]
};

// The sliding-window feasibility filter of the paper's Algorithm 1.
struct FilterOptions {
  bool enabled = true;
  int window = 5;                   // N: accepted norms kept
  double max_norm_deviation = 7.5;  // T1 [m/s]: |mean window norm - |v_k|| must be below
  double max_acceleration = 10.0;   // a_max [m/s^2]: |v_k - v_k-1| / dt must be below
};

// [noise]: the per-detection noise scale s_i of a Doppler residual, passed to the rejector and
// the solver (ABI 1.1 row_scale): s_i^2 = sigma_d^2 + v^T J_i Sigma_theta J_i^T v, J_i the
// derivative of detection i's unit direction w.r.t. azimuth and elevation, Sigma_theta =
// diag(sigma_az^2, sigma_el^2), v the motion model's prediction ([selection]) or the last
// accepted estimate. An angular error moves a static detection's residual by about |v| dtheta,
// so the band grows with speed. Off: no scales are given (the paper's fixed band).
// With `estimate`, the three sigmas are the starting point of an online estimate from the
// chosen inliers of each scan (NoiseEstimator in rave/pipeline/noise_model.hpp), remembered over
// about `memory_scans` scans. `min_scale` is a floor under every s_i: no residual is trusted
// more finely than, say, the radar's Doppler resolution or its time-stamp error, and the weights
// of the refinement stay within (s_max / min_scale)^2 of each other.
// How the online estimate sets the sigmas' common level (`level`): "mean", the weighted mean of
// the inliers' squared residuals; "median", their median (NoiseEstimator).
enum class NoiseLevel { mean, median };

struct NoiseOptions {
  bool enabled = false;
  double sigma_doppler = 0.05;       // [m/s]
  double sigma_azimuth_deg = 1.0;    // [deg]
  double sigma_elevation_deg = 1.0;  // [deg]
  bool estimate = false;
  double memory_scans = 50.0;
  double min_scale = 0.0;  // [m/s] floor of every s_i; 0: none
  NoiseLevel level = NoiseLevel::mean;
};

// [selection]: several modes per scan chosen over time (rave/pipeline/mode_selection.hpp).
enum class OutputKind { per_scan, filtered };
struct SelectionOptions {
  bool enabled = false;
  int modes = 4;  // hypotheses asked of the rejector
  double min_acceleration = 0.3;
  double max_acceleration = 5.0;
  double acceleration_gain = 2.0;
  int acceleration_window = 10;
  double gate_chi2 = 0.0;  // 0: the 99.9 % chi-square quantile
  int min_inliers = 12;
  int relock_scans = 3;
  double max_gap_s = 1.0;
  double weak_mode_gate = 0.0;         // 0: off (ModeSelectionOptions::weak_mode_gate)
  double gate_min_acceleration = 0.0;  // 0: off (ModeSelectionOptions::gate_min_acceleration)
  // per_scan: the refined estimate of the chosen mode; filtered: the motion model's estimate
  // after the scan (causal) and its covariance.
  OutputKind output = OutputKind::per_scan;
};

// One plugin key/value, owned, with the line it came from for error messages.
struct PluginOption {
  std::string key;
  rave_value_type type = RAVE_VALUE_DOUBLE;
  int64_t int_value = 0;
  double double_value = 0.0;
  std::string string_value;
  int line = 0;
};

struct PluginSelection {
  std::string table;  // "rejector" or "solver", for messages
  std::string id;     // the plugin id
  int line = 0;       // line of the `plugin` key
  std::vector<PluginOption> options;
};

struct PipelineOptions {
  int dimensions = 0;  // 0 = per scan: 2 when every z is 0, else 3
  // A scan whose inlier directions give a normal matrix H^T H with a larger 2-norm condition
  // number is degenerate (status failed).
  double max_condition_number = 1e4;
  uint64_t seed = 1;  // scan k's rejector gets derive_seed(seed, k)
  GateOptions gate;
  ZeroVelocityOptions zero_velocity;
  PluginSelection rejector{"rejector", "ransac", 0, {}};
  PluginSelection solver{"solver", "ls", 0, {}};
  FilterOptions filter;
  NoiseOptions noise;
  SelectionOptions selection;
};

struct Config {
  std::filesystem::path file;  // where it was read from ("<text>" for parse_config)
  std::vector<std::filesystem::path> plugin_path;  // [pipeline] plugin_path, relative to file
  PipelineOptions pipeline;
};

Config load_config(const std::filesystem::path& file);
// The same from text; `name` stands in for the file name in messages and relative paths.
Config parse_config(const std::string& text, const std::filesystem::path& name);

}  // namespace rave
