// The benchmark harness: loads the plugins, registers every benchmark at run time, runs them.
//
//   build-harness/bin/rave_bench [--benchmark_filter=REGEX] [--benchmark_out=FILE.json
//                                 --benchmark_out_format=json]
#include <benchmark/benchmark.h>

#include <cstdio>

#include "bench_data.hpp"
#include "rave/error.hpp"

namespace rave::bench {
void register_plugin_benchmarks();
void register_pipeline_benchmarks();
void register_throughput_benchmarks();
void register_rig_benchmarks();
#ifdef RAVE_BENCH_IO
void register_io_benchmarks();
#endif
}  // namespace rave::bench

int main(int argc, char** argv) {
  try {
    rave::bench::load_registry();
    rave::bench::register_plugin_benchmarks();
    rave::bench::register_pipeline_benchmarks();
    rave::bench::register_throughput_benchmarks();
    rave::bench::register_rig_benchmarks();
#ifdef RAVE_BENCH_IO
    rave::bench::register_io_benchmarks();
#endif
  } catch (const rave::InputError& e) {
    std::fprintf(stderr, "rave_bench: error: %s\n", e.what());
    return 1;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
