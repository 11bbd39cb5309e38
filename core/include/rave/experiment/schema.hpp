// rave/experiment/schema.hpp - the experiment file: which pipelines run on which sequences, and
// which tables show them.
//
//   [experiment]  threads = 2, optional seeds = N, seed, baseline, catastrophic_bound,
//                 isolate = false, cell_timeout_s = 0 (no limit)
//   [[pipeline]]  name, config (a pipeline TOML), optional label, filter, zero_velocity, seeds
//   [[sweep]]     name, config, optional label, filter, zero_velocity, seeds, mode = "grid" |
//                 "zip", [sweep.values] with a list of values per config key
//                 (rejector.inlier_threshold = [0.1, 0.15]): one pipeline per combination
//   [[sequence]]  name, path (anything io::open_source reads, synthetic:NAME included),
//                 optional truth, topic, fields, truth_topic, radar_translation = [x, y, z],
//                 radar_rpy_deg = [roll, pitch, yaw]
//   [[table]]     name, optional title, pipelines = [...] (a sweep's name: all of its
//                 pipelines), sequences = [...] (default: all), baseline
//   [plots]       pipelines = [...] drawn against the truth over time
//   [[rig]]       name, path (a radars.toml, rave/rig.hpp), truth (the vehicle's vehicle.csv),
//                 optional gyro (imu.csv: stamp,gyro_z[,...]): the odometry table's columns
//   [odometry]    optional pipelines = [...] (default: every pipeline), fusion = "detections" |
//                 "naive" | "filter" or a list of them (default detections), single_radars = true,
//                 calibrate_yaw = false, unaided = false, identify_noise = false,
//                 truth_yaw = false (rave/experiment/odometry.hpp)
//
// An experiment with a [[rig]] needs no [[sequence]]. Paths are relative to the experiment file.
// Every error names the file, the line, the table
// ("[[pipeline]] 2") and the key. The pipeline configs are loaded (and checked) here; the
// sequences are only described: reading them is the runner's job.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rave/config.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/loader.hpp"
#include "rave/motion/rig_estimator.hpp"

namespace rave::experiment {

// One config key's value in a pipeline made by a [[sweep]].
struct SweepValue {
  std::string key;   // the config key, e.g. "rejector.inlier_threshold"
  std::string text;  // the value as names and tables print it: "0.1", "30", "true", "msac"

  friend bool operator==(const SweepValue&, const SweepValue&) = default;
};

struct PipelineSpec {
  std::string name;   // unique; names output files
  std::string label;  // for tables (default: the name)
  Config config;      // with the experiment's filter / zero_velocity switches applied
  // Runs per sequence when Experiment::seeded: seed indices 0..seeds-1 (1 for a method declared
  // deterministic: it is run once and its interval over seeds has zero width).
  int seeds = 1;
  std::string sweep{};                     // the [[sweep]] it comes from; empty for a [[pipeline]]
  std::vector<SweepValue> sweep_values{};  // its combination, in the sweep's order of keys
  std::string origin{};                    // "exp.toml:12: [[sweep]] 1: " for messages
};

struct SequenceSpec {
  std::string name;  // unique; names output files and table columns
  std::filesystem::path path;
  io::SourceOptions options;
};

// A vehicle with several radars, scored by dead reckoning against its truth.
struct RigSpec {
  std::string name;
  std::filesystem::path rig;    // radars.toml
  std::filesystem::path truth;  // vehicle.csv
  std::filesystem::path gyro;   // imu.csv; empty: the rig has no gyro
  // [s] added to every radar's own time_offset (rave/rig.hpp): the rig's clock against the
  // truth's, for a radars.toml one cannot edit (a data set's, read-only).
  double time_offset = 0.0;
};

// What the odometry table runs on every rig (rave/experiment/odometry.hpp).
struct OdometrySpec {
  std::vector<std::size_t> pipelines;  // indices into Experiment::pipelines
  // Each fused on every rig, in this order (one row, and one with the gyro, per method).
  std::vector<motion::FusionMethod> fusions = {motion::FusionMethod::detections};
  bool single_radars = true;   // each radar alone (with the gyro when the rig has one)
  bool calibrate_yaw = false;  // each fusion also with the mounting yaws calibrated first
  bool unaided = false;        // each fusion also without the heading aid (heading_aid.hpp)
  // each filter fusion also with its noise identified first (rig_estimator.hpp: identify_noise)
  bool identify_noise = false;
  bool truth_yaw = false;  // each fused row and radar alone also with the truth's yaw rate (oracle)
};

struct TableSpec {
  std::string name, title;
  std::vector<std::size_t> pipelines, sequences;  // indices into Experiment's lists
  // The pipeline the others are compared with, scan by scan ([[table]] baseline, else
  // [experiment] baseline); it must be one of the table's pipelines.
  std::optional<std::size_t> baseline{};
};

struct Experiment {
  std::filesystem::path file;
  int threads = 2;
  // Each cell in a child process (rave/experiment/isolated_cells.hpp); a time limit per cell
  // [s] (0: none) can only be enforced on a child, so a limit turns isolation on.
  bool isolate = false;
  double cell_timeout_s = 0.0;
  std::vector<PipelineSpec> pipelines;  // the [[pipeline]]s, then each [[sweep]]'s combinations
  std::vector<SequenceSpec> sequences;
  std::vector<TableSpec> tables;  // an "all" table of everything when the file has none
  std::vector<std::string> plot_pipelines;
  std::vector<RigSpec> rigs;  // empty: no odometry table
  OdometrySpec odometry;
  // Some `seeds` key is set: cell (p, s, i) runs with [pipeline] seed = run_seed(*this, i)
  // instead of its config's own seed. Without, every cell keeps its config's seed (today's runs).
  bool seeded = false;
  uint64_t seed = 1;                    // [experiment] seed, the root of the derived seeds
  std::vector<std::string> sweep_keys;  // every swept key, in order of first appearance
  // The tables show intervals, the baseline comparison and the catastrophic rate: set by seeds,
  // a sweep, a baseline or catastrophic_bound. Without, the tables are as before.
  bool statistics = false;
  double catastrophic_bound = 0.3;  // [m/s] on the error norm |v_est - v_true|
};

// The seed of run `seed_index` (0-based) of every pipeline of a seeded experiment.
uint64_t run_seed(const Experiment& experiment, std::size_t seed_index);

// Makes every pipeline once with the registry's plugins, so that a bad plugin or option is
// refused before any data is read; for a swept pipeline the message names its [[sweep]] too.
void check_pipelines(const Experiment& experiment, const PluginRegistry& registry);
// One pipeline's check; a swept pipeline's message names its [[sweep]] and combination.
void check_pipeline(const PipelineSpec& pipeline, const PluginRegistry& registry);

// Whether the file must list [[sequence]]s; `optional` when the command line gives the sequence.
enum class Sequences { required, optional };

// A [[sequence]] with `pattern` instead of `path` stands for every sequence the pattern matches
// (rave/io/sequence_pattern.hpp), in its stable order; `{data_root}` in a pattern or path is
// replaced by `data_root` when given (rave experiment --data-root), else by [experiment]
// data_root, relative to the experiment file.
Experiment load_experiment(const std::filesystem::path& file, Sequences sequences,
                           const std::filesystem::path& data_root = {});
// The same from text; `file` names it in messages and is the base of relative paths.
Experiment parse_experiment(const std::string& text, const std::filesystem::path& file,
                            Sequences sequences, const std::filesystem::path& data_root = {});

// Replaces the file's sequences by one (rave experiment --scans): every table then has this one
// column.
void use_only_sequence(Experiment& experiment, SequenceSpec sequence);

// A name fit for a file: every character but [A-Za-z0-9._-] becomes '_'.
std::string file_name(std::string name);

}  // namespace rave::experiment
