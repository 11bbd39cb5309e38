// Each plugin alone on one 3-D scan: rejectors from scratch (no prior), solvers on the true
// inliers warm-started 0.07 m/s off the truth (as the pipeline starts them from the rejector).
#include <benchmark/benchmark.h>

#include <cmath>

#include "bench_data.hpp"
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
  const PluginSelection selection{"rejector", info->descriptor->id, 0, {}};
  PluginInstance instance(registry(), selection, RAVE_PLUGIN_KIND_OUTLIER_REJECTOR, "<bench>");
  rave_plugin_instance* p = instance.get();
  rave_rejector_input in{};
  in.struct_size = sizeof in;
  in.dimensions = 3;
  in.detections = data.scan.view();
  std::vector<uint8_t> mask(detections);
  rave_rejector_output out{};
  out.struct_size = sizeof out;
  out.mask_capacity = detections;
  out.inlier_mask = mask.data();
  rave_rejector_stats stats{};
  stats.struct_size = sizeof stats;
  double error_sum = 0.0, iterations = 0.0;
  std::size_t runs = 0, failures = 0;
  uint64_t k = 0;
  for (auto _ : state) {
    in.seed = sdk::derive_seed(7, k++);
    const rave_status status = p->reject(p, &in, &out, &stats);
    benchmark::DoNotOptimize(out.velocity);
    if (status != RAVE_STATUS_OK) {
      ++failures;
      continue;
    }
    error_sum += (Eigen::Vector3d(out.velocity[0], out.velocity[1], out.velocity[2]) - data.velocity).norm();
    iterations += stats.iterations;
    ++runs;
  }
  state.counters["err_mps"] = runs ? error_sum / static_cast<double>(runs) : NAN;
  state.counters["iterations"] = runs ? iterations / static_cast<double>(runs) : NAN;
  state.counters["failures"] = static_cast<double>(failures);
  state.SetItemsProcessed(state.iterations());
}

void solver_benchmark(benchmark::State& state, const PluginInfo* info, uint32_t detections) {
  const synthetic::LabeledScan data = plugin_scan(detections);
  const PluginSelection selection{"solver", info->descriptor->id, 0, {}};
  PluginInstance instance(registry(), selection, RAVE_PLUGIN_KIND_SOLVER, "<bench>");
  rave_plugin_instance* p = instance.get();
  rave_solver_input in{};
  in.struct_size = sizeof in;
  in.dimensions = 3;
  in.detections = data.scan.view();
  in.inlier_mask = data.is_inlier.data();
  const Eigen::Vector3d start = data.velocity + Eigen::Vector3d(0.05, -0.04, 0.03);
  for (int i = 0; i < 3; ++i) in.initial_velocity[i] = start(i);
  rave_solver_output out{};
  out.struct_size = sizeof out;
  rave_solver_stats stats{};
  stats.struct_size = sizeof stats;
  double error = NAN, iterations = 0.0;
  std::size_t failures = 0;
  for (auto _ : state) {
    const rave_status status = p->solve(p, &in, &out, &stats);
    benchmark::DoNotOptimize(out.velocity);
    if (status != RAVE_STATUS_OK) ++failures;
  }
  error = (Eigen::Vector3d(out.velocity[0], out.velocity[1], out.velocity[2]) - data.velocity).norm();
  iterations = stats.iterations;
  state.counters["err_mps"] = error;
  state.counters["iterations"] = iterations;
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
        benchmark::RegisterBenchmark(name.c_str(), rejector_benchmark, &info, n)->Unit(benchmark::kMicrosecond);
      } else if (info.descriptor->kind == RAVE_PLUGIN_KIND_SOLVER) {
        benchmark::RegisterBenchmark(name.c_str(), solver_benchmark, &info, n)->Unit(benchmark::kMicrosecond);
      }
    }
  }
}

}  // namespace rave::bench
