// Scans per second on 1 and 2 threads, each thread with its own Pipeline (its own plugin
// instances) over the same read-only scans: the scaling the experiment runner relies on.
// One iteration is one run_sequence() pass over the scans. Wall-clock rates (UseRealTime):
// items_per_second is the scans/s of all threads together.
#include <benchmark/benchmark.h>

#include "bench_data.hpp"
#include "rave/experiment/run_sequence.hpp"
#include "rave/pipeline/pipeline.hpp"

namespace rave::bench {

namespace {

void throughput_benchmark(benchmark::State& state, const NamedConfig* config) {
  const Sequence& data = sequence("vehicle_urban_3d", 300);
  Pipeline pipeline(config->config, registry());
  for (auto _ : state) {
    const SequenceRun run = run_sequence(pipeline, data.scans, nullptr);
    benchmark::DoNotOptimize(run.estimates.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * data.scans.size()));
}

}  // namespace

void register_throughput_benchmarks() {
  // Build the data before any thread starts timing.
  sequence("vehicle_urban_3d", 300);
  for (const NamedConfig& config : pipelines()) {
    if (config.name != "ransac_ls" && config.name != "ransac_bfgs_cauchy") continue;
    register_guarded("throughput/" + config.name + "/vehicle_urban_3d/n=300", throughput_benchmark,
                     &config)
        ->Threads(1)
        ->Threads(2)
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace rave::bench
