// The benchmark harness: loads the plugins, registers every benchmark at run time, runs them.
//
//   build-harness/bin/rave_bench [--benchmark_filter=REGEX] [--benchmark_out=FILE.json
//                                 --benchmark_out_format=json]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <exception>

#include "bench_data.hpp"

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
    rave::bench::scans_per_sequence();  // a bad $RAVE_BENCH_SCANS stops the run here, once
    rave::bench::load_registry();
    rave::bench::register_plugin_benchmarks();
    rave::bench::register_pipeline_benchmarks();
    rave::bench::register_throughput_benchmarks();
    rave::bench::register_rig_benchmarks();
#ifdef RAVE_BENCH_IO
    rave::bench::register_io_benchmarks();
#endif
  } catch (const std::exception& e) {
    // Building a benchmark's data or loading the plugins failed before any benchmark ran.
    std::fprintf(stderr, "rave_bench: error: %s\n", e.what());
    return 1;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (const int failed = rave::bench::failed_benchmarks; failed > 0) {
    std::fprintf(stderr,
                 "rave_bench: error: %d benchmark(s) failed (their error is in the report)\n",
                 failed);
    return 1;
  }
  return 0;
}
