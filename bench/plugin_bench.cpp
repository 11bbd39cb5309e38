// Each plugin alone on one 3-D scan: rejectors from scratch (no prior), solvers on the true
// inliers warm-started 0.07 m/s off the truth (as the pipeline starts them from the rejector).
#include <benchmark/benchmark.h>

#include <cmath>

#include "bench_data.hpp"
#include "rave/plugins/client.hpp"
#include "rave/sdk/random.hpp"
#include "rave/synthetic.hpp"

namespace rave::bench {

namespace {

synthetic::LabeledScan plugin_scan(uint32_t detections) {
  synthetic::ScanSpec spec;
  spec.detections = detections;
  spec.dimensions = 3;
  spec.outlier_fraction = 0.3;
  spec.doppler_noise = 0.05;
  spec.seed = 42;
  return synthetic::make_scan(spec);
}

void rejector_benchmark(benchmark::State& state, const PluginInfo* info, uint32_t detections) {
  const synthetic::LabeledScan data = plugin_scan(detections);
  PluginInstance instance(*info->descriptor);
  RejectRequest request;
  request.scan = &data.scan;
  request.dimensions = 3;
  RejectResult result;
  double error_sum = 0.0, iterations = 0.0;
  std::size_t runs = 0, failures = 0;
  uint64_t k = 0;
  for (auto _ : state) {
    request.seed = sdk::derive_seed(7, k++);
    instance.reject(request, result);
    benchmark::DoNotOptimize(result.velocity);
    if (!result.ok()) {
      ++failures;
      continue;
    }
    error_sum += (result.velocity - data.velocity).norm();
    iterations += result.stats.iterations;
    ++runs;
  }
  state.counters["err_mps"] = runs ? error_sum / static_cast<double>(runs) : NAN;
  state.counters["iterations"] = runs ? iterations / static_cast<double>(runs) : NAN;
  state.counters["failures"] = static_cast<double>(failures);
  state.SetItemsProcessed(state.iterations());
}

void solver_benchmark(benchmark::State& state, const PluginInfo* info, uint32_t detections) {
  const synthetic::LabeledScan data = plugin_scan(detections);
  PluginInstance instance(*info->descriptor);
  SolveRequest request;
  request.scan = &data.scan;
  request.dimensions = 3;
  request.inlier_mask = data.is_inlier;
  request.initial_velocity = data.velocity + Eigen::Vector3d(0.05, -0.04, 0.03);
  SolveResult result;
  std::size_t failures = 0;
  for (auto _ : state) {
    instance.solve(request, result);
    benchmark::DoNotOptimize(result.velocity);
    if (!result.ok()) ++failures;
  }
  state.counters["err_mps"] = (result.velocity - data.velocity).norm();
  state.counters["iterations"] = result.stats.iterations;
  state.counters["failures"] = static_cast<double>(failures);
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

void register_plugin_benchmarks() {
  for (const PluginInfo& info : registry().plugins()) {
    for (const uint32_t n : kDetections) {
      const std::string name = std::string("plugin/") + kind_name(info.descriptor->kind) + "/" +
                               info.descriptor->id + "/3d/n=" + std::to_string(n);
      if (info.descriptor->kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR) {
        register_guarded(name, rejector_benchmark, &info, n)->Unit(benchmark::kMicrosecond);
      } else if (info.descriptor->kind == RAVE_PLUGIN_KIND_SOLVER) {
        register_guarded(name, solver_benchmark, &info, n)->Unit(benchmark::kMicrosecond);
      }
    }
  }
}

}  // namespace rave::bench
