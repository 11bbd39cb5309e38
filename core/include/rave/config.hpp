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
