// Whole pipelines (gate -> zero-velocity -> reject -> solve -> filter) per scenario and
// detections per scan, through run_sequence() as every caller runs them. The scans are built
// before the timed loop; one iteration is one pass over a sequence of scans_per_sequence() scans,
// so the warm start and the filter behave as on real data. Counters: time_per_scan (wall clock),
// RMSE per axis against the truth, coverage (emitted / scans), and the median and p95 of the
// pipeline's own per-scan time (ScanEstimate::runtime_us); items_per_second counts scans.
//
// pipeline_cold/...: one scan per iteration, each from cold caches, as a live node sees its scans
// at 10 Hz (docs/benchmarking.md, "Cold scans"): before each scan (untimed) every cache line of a
// 64 MB buffer is written, more than the L2 and L3 of the machines we measure on. Four passes
// over the sequence (256 scans; 32 in ctest's RAVE_BENCH_SCANS=8): the eviction takes about 5 ms
// a scan, so a time-based iteration count would run for minutes.
// Counters: the median and p95 of the pipeline's own per-scan time (ScanEstimate::runtime_us).
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "bench_data.hpp"
#include "rave/experiment/run_sequence.hpp"
#include "rave/io/synthetic_source.hpp"
#include "rave/pipeline/pipeline.hpp"

namespace rave::bench {

namespace {

void pipeline_benchmark(benchmark::State& state, const NamedConfig* config, std::string scenario,
                        uint32_t detections) {
  const Sequence& data = sequence(scenario, detections);
  std::vector<TruthSample> truth;
  for (std::size_t k = 0; k < data.scans.size(); ++k) {
    truth.push_back({data.scans[k].stamp, data.truth[k]});
  }
  Pipeline pipeline(config->config, registry());
  SequenceRun run;
  std::vector<double> times;
  for (auto _ : state) {
    run = run_sequence(pipeline, data.scans, &truth);
    benchmark::DoNotOptimize(run.estimates.data());
    if (times.size() < (1u << 16)) {
      times.insert(times.end(), run.runtimes_us.begin(), run.runtimes_us.end());
    }
  }
  // Every pass gives the same estimates (run_sequence starts the pipeline afresh): the last
  // pass's score is every pass's.
  const Eigen::Vector3d& rmse = run.score.errors.rmse;
  state.counters["rmse_vx"] = rmse.x();
  state.counters["rmse_vy"] = rmse.y();
  state.counters["rmse_vz"] = rmse.z();  // NaN in 2-D
  state.counters["coverage"] = run.score.coverage;
  state.counters["p50_us"] = quantile(times, 0.5);
  state.counters["p95_us"] = quantile(times, 0.95);
  const auto scans = static_cast<double>(state.iterations() * data.scans.size());
  state.SetItemsProcessed(static_cast<int64_t>(scans));
  // Seconds per scan, wall clock: the figure the timing targets are stated in.
  state.counters["time_per_scan"] =
      benchmark::Counter(scans, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void pipeline_cold_benchmark(benchmark::State& state, const NamedConfig* config,
                             std::string scenario, uint32_t detections) {
  const Sequence& data = sequence(scenario, detections);
  std::vector<unsigned char> evictor(std::size_t{64} << 20, 0);
  auto pipeline = std::make_unique<Pipeline>(config->config, registry());
  std::vector<double> times;
  std::size_t k = 0;
  for (auto _ : state) {
    state.PauseTiming();
    if (k == data.scans.size()) {  // the stamps start again: so does the pipeline
      pipeline = std::make_unique<Pipeline>(config->config, registry());
      k = 0;
    }
    for (std::size_t i = 0; i < evictor.size(); i += 64) ++evictor[i];
    benchmark::ClobberMemory();
    state.ResumeTiming();
    const ScanEstimate estimate = pipeline->process(data.scans[k], k);
    benchmark::DoNotOptimize(estimate.velocity.data());
    times.push_back(estimate.runtime_us);
    ++k;
  }
  state.counters["p50_us"] = quantile(times, 0.5);
  state.counters["p95_us"] = quantile(times, 0.95);
}

}  // namespace

void register_pipeline_benchmarks() {
  for (const NamedConfig& config : pipelines()) {
    for (const std::string& scenario : io::synthetic_scenario_names()) {
      for (const uint32_t n : kDetections) {
        const std::string name =
            "pipeline/" + config.name + "/" + scenario + "/n=" + std::to_string(n);
        register_guarded(name, pipeline_benchmark, &config, scenario, n)
            ->Unit(benchmark::kMicrosecond);
      }
    }
  }
  // The live node's case (300-detection 3-D scans at 10 Hz, bench/ros_latency.cpp), for the
  // default and the paper's pipeline.
  for (const NamedConfig& config : pipelines()) {
    if (config.name != "default" && config.name != "ransac_ls_filter") continue;
    register_guarded("pipeline_cold/" + config.name + "/vehicle_urban_3d/n=300",
                     pipeline_cold_benchmark, &config, std::string("vehicle_urban_3d"), 300u)
        ->Unit(benchmark::kMicrosecond)
        ->Iterations(4 * static_cast<int64_t>(scans_per_sequence()));
  }
}

}  // namespace rave::bench
