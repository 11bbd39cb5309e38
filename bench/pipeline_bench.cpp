// Whole pipelines (gate -> zero-velocity -> reject -> solve -> filter) per scenario and
// detections per scan, through run_sequence() as every caller runs them. The scans are built
// before the timed loop; one iteration is one pass over a sequence of scans_per_sequence() scans,
// so the warm start and the filter behave as on real data. Counters: time_per_scan (wall clock),
// RMSE per axis against the truth, coverage (emitted / scans), and the median and p95 of the
// pipeline's own per-scan time (ScanEstimate::runtime_us); items_per_second counts scans.
#include <benchmark/benchmark.h>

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
}

}  // namespace rave::bench
