// Whole pipelines (gate -> zero-velocity -> reject -> solve -> filter) per scenario and
// detections per scan. The scans are built before the timed loop; the loop cycles through a
// sequence of kScansPerSequence scans so the warm start and the filter behave as on real data.
// Counters: RMSE per axis against the truth, coverage (emitted / processed), and the median and
// p95 of the pipeline's own per-scan time (ScanEstimate::runtime_us).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "bench_data.hpp"
#include "rave/io/synthetic_source.hpp"
#include "rave/pipeline/pipeline.hpp"

namespace rave::bench {

namespace {

double percentile(std::vector<double>& v, double q) {
  if (v.empty()) return NAN;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

void pipeline_benchmark(benchmark::State& state, const NamedConfig* config, std::string scenario,
                        uint32_t detections) {
  const Sequence& data = sequence(scenario, detections);
  Pipeline pipeline(config->config, registry());
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  std::size_t emitted = 0, processed = 0;
  std::vector<double> times;
  times.reserve(1 << 16);
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == data.scans.size()) {
      k = 0;
      pipeline.reset();  // the sequence starts over: no warm start across the jump
    }
    const ScanEstimate e = pipeline.process(data.scans[k], k);
    benchmark::DoNotOptimize(e.velocity);
    ++processed;
    if (e.emitted()) {
      ++emitted;
      sum_sq += (e.velocity - data.truth[k]).cwiseAbs2();
    }
    if (times.size() < times.capacity()) times.push_back(e.runtime_us);
    ++k;
  }
  const Eigen::Vector3d rmse = emitted ? Eigen::Vector3d((sum_sq / static_cast<double>(emitted)).cwiseSqrt())
                                       : Eigen::Vector3d::Constant(NAN);
  state.counters["rmse_vx"] = rmse.x();
  state.counters["rmse_vy"] = rmse.y();
  state.counters["rmse_vz"] = scenario.ends_with("_2d") ? NAN : rmse.z();
  state.counters["coverage"] = processed ? static_cast<double>(emitted) / static_cast<double>(processed) : NAN;
  state.counters["p50_us"] = percentile(times, 0.5);
  state.counters["p95_us"] = percentile(times, 0.95);
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

void register_pipeline_benchmarks() {
  for (const NamedConfig& config : pipelines()) {
    for (const std::string& scenario : io::synthetic_scenario_names()) {
      for (const uint32_t n : kDetections) {
        const std::string name = "pipeline/" + config.name + "/" + scenario + "/n=" + std::to_string(n);
        benchmark::RegisterBenchmark(name.c_str(), pipeline_benchmark, &config, scenario, n)
            ->Unit(benchmark::kMicrosecond);
      }
    }
  }
}

}  // namespace rave::bench
