// One fused output step of the multi-radar estimator (rave/motion/detection_fusion.hpp) on the
// recorded rigs: the scans within +-40 ms of a step, every radar's gated detections as one
// linear model, the config's rejector and solver (configs/default.toml: ransac + ls) through the
// plugin ABI, the motion model's update. The scans are read and gated before the timed loop
// (gating is per scan, not per step); each iteration is the next output step of the recording,
// in order, the motion model starting afresh when the recording wraps around. Counters: p50_us
// and p95_us of the step (steady clock around DetectionFusion::step), rows per step, solved
// share. Registered only when ../shared/data holds the rigs.
//
// heading_aid/<rig>: the heading aid (rave/motion/heading_aid.hpp) over the whole recording, on
// the unaided body motion of the default fusion (computed before the timed loop): the clouds,
// their registrations and the yaw-rate correction. Counters: us_per_step (the pass's time shared
// out over the recording's output steps) and changes (registered heading changes).
//
// rig_estimate/<fusion>[_calibrated]/<rig>: the whole offline estimate, estimate_rig() on the
// scans as read (every radar's pipeline or the detection fusion, the calibration's extra fusion,
// the heading aid), per output step. Reading the files is not timed. Counter: us_per_step.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench_data.hpp"
#include "rave/experiment/run_sequence.hpp"
#include "rave/motion/detection_fusion.hpp"
#include "rave/motion/rig_estimator.hpp"

namespace rave::bench {

namespace {

struct RigSteps {
  rave::Rig rig;
  motion::RigScans raw;
  motion::BodyAxes axes = motion::BodyAxes::planar;
  std::vector<motion::RigScan> scans;
  std::vector<double> stamps;                                // the output steps
  std::vector<std::vector<const motion::RigScan*>> windows;  // each step's scans
};

std::unique_ptr<RigSteps> load_steps(const std::filesystem::path& rig_file, const Config& config,
                                     double window) {
  auto steps = std::make_unique<RigSteps>();
  steps->rig = rave::load_rig(rig_file);
  steps->raw = motion::read_rig_scans(steps->rig);
  steps->axes = motion::rig_axes(steps->rig, steps->raw.scans);
  steps->scans = motion::gate_rig_scans(config.pipeline, steps->raw.scans);
  std::size_t first = 0;
  for (std::size_t k = 0; k < steps->scans.size(); ++k) {
    const double stamp = steps->scans[k].scan.stamp;
    if (k > 0 && stamp == steps->scans[k - 1].scan.stamp) continue;
    while (steps->scans[first].scan.stamp < stamp - window) ++first;
    auto& in_window = steps->windows.emplace_back();
    for (std::size_t j = first;
         j < steps->scans.size() && steps->scans[j].scan.stamp <= stamp + window; ++j) {
      in_window.push_back(&steps->scans[j]);
    }
    steps->stamps.push_back(stamp);
  }
  return steps;
}

// A config whose plugins do not serve linear models (ABI 1.1): the benchmark is skipped with the
// plugin's message, not failed.
void skip_without_linear_models(benchmark::State& state, const PluginError& e) {
  state.SkipWithError(e.what());
  for (auto _ : state) {
  }
}

void fused_step_benchmark(benchmark::State& state, const RigSteps* steps, const Config* config) {
  std::optional<motion::DetectionFusion> made;
  try {
    made.emplace(*config, registry(), steps->rig, steps->axes);
  } catch (const PluginError& e) {
    skip_without_linear_models(state, e);
    return;
  }
  motion::DetectionFusion& fusion = *made;
  std::vector<double> times;
  double rows = 0.0, solved = 0.0;
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == steps->stamps.size()) {
      k = 0;
      fusion.reset();
    }
    const auto start = std::chrono::steady_clock::now();
    const motion::FusedStep& step = fusion.step(steps->stamps[k], steps->windows[k], k);
    times.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
            .count());
    benchmark::DoNotOptimize(step.solution.data());
    rows += step.rows;
    solved += step.solved ? 1.0 : 0.0;
    ++k;
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["p50_us"] = quantile(times, 0.5);
  state.counters["p95_us"] = quantile(times, 0.95);
  state.counters["rows"] = rows / n;
  state.counters["solved"] = solved / n;
  state.counters["radars"] = static_cast<double>(steps->rig.radars.size());
}

void heading_aid_benchmark(benchmark::State& state, const RigSteps* steps, const Config* config) {
  motion::RigEstimateOptions unaided;
  unaided.heading_aid = false;
  std::vector<motion::BodyEstimate> body;
  try {
    body = motion::estimate_rig(*config, registry(), steps->rig, steps->raw, unaided);
  } catch (const PluginError& e) {
    skip_without_linear_models(state, e);
    return;
  }
  std::vector<motion::HeadingChange> changes;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const auto aided = motion::aid_heading(steps->rig, steps->scans, body, {}, &changes);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    benchmark::DoNotOptimize(aided.data());
  }
  state.counters["us_per_step"] =
      seconds * 1e6 /
      static_cast<double>(state.iterations() * std::max<std::size_t>(1, body.size()));
  state.counters["changes"] = static_cast<double>(changes.size());
}

void rig_estimate_benchmark(benchmark::State& state, const RigSteps* steps, const Config* config,
                            motion::RigEstimateOptions options) {
  // One untimed run first: a config whose plugins cannot serve the rig is skipped as above.
  try {
    motion::estimate_rig(*config, registry(), steps->rig, steps->raw, options);
  } catch (const PluginError& e) {
    skip_without_linear_models(state, e);
    return;
  }
  std::size_t outputs = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const std::vector<motion::BodyEstimate> body =
        motion::estimate_rig(*config, registry(), steps->rig, steps->raw, options);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    outputs += body.size();
    benchmark::DoNotOptimize(body.data());
  }
  state.counters["us_per_step"] =
      seconds * 1e6 / static_cast<double>(std::max<std::size_t>(1, outputs));
}

}  // namespace

void register_rig_benchmarks() {
  // RAVE_BENCH_RIG_CONFIG names another config (e.g. other plugins serving linear models).
  const char* chosen = std::getenv("RAVE_BENCH_RIG_CONFIG");
  static const Config config = load_config(
      chosen != nullptr ? std::filesystem::path(chosen)
                        : std::filesystem::path(RAVE_SOURCE_DIR) / "configs/default.toml");
  static std::vector<std::unique_ptr<RigSteps>> rigs;
  const std::filesystem::path data = std::filesystem::path(RAVE_SOURCE_DIR) / "../shared/data";
  for (const char* name : {"radarscenes_108", "nuscenes_0061", "nuscenes_0103"}) {
    const std::filesystem::path rig_file = data / name / "radars.toml";
    if (!std::filesystem::exists(rig_file)) continue;
    rigs.push_back(load_steps(rig_file, config, motion::DetectionFusionOptions{}.window));
    const std::string bench_name =
        "rig_step/" + config.pipeline.rejector.id + "_" + config.pipeline.solver.id + "/" + name;
    register_guarded(bench_name, fused_step_benchmark, rigs.back().get(), &config)
        ->Unit(benchmark::kMicrosecond);
    register_guarded(std::string("heading_aid/") + name, heading_aid_benchmark, rigs.back().get(),
                     &config)
        ->Unit(benchmark::kMillisecond);
    for (const motion::FusionMethod fusion :
         {motion::FusionMethod::detections, motion::FusionMethod::filter}) {
      for (const bool calibrated : {false, true}) {
        motion::RigEstimateOptions options;
        options.fusion = fusion;
        options.calibrate_yaw = calibrated;
        const std::string label = std::string("rig_estimate/") +
                                  motion::fusion_method_name(fusion) +
                                  (calibrated ? "_calibrated/" : "/") + name;
        register_guarded(label, rig_estimate_benchmark, rigs.back().get(), &config, options)
            ->Unit(benchmark::kMillisecond);
      }
    }
    // The recommended configuration: the filter fusion with its noise identified first (each
    // of its two fusions identifies its own) and the mounting yaws calibrated.
    motion::RigEstimateOptions identified;
    identified.fusion = motion::FusionMethod::filter;
    identified.calibrate_yaw = identified.identify_noise = true;
    register_guarded(std::string("rig_estimate/filter_identified_calibrated/") + name,
                     rig_estimate_benchmark, rigs.back().get(), &config, identified)
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace rave::bench
