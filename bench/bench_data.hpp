// Shared by the benchmark files: the plugin registry, the pipelines and the prebuilt scans.
#pragma once

#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdint>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "rave/config.hpp"
#include "rave/loader.hpp"
#include "rave/scan.hpp"

namespace rave::bench {

// Loaded once in main, then shared read-only (also by the threads of the throughput benchmark).
const PluginRegistry& registry();
void load_registry();

struct NamedConfig {
  std::string name;
  Config config;
};

// The pipelines benchmarked: configs/experiments/pipelines/*.toml plus ransac_ls_fixed87 (RANSAC
// with a fixed hypothesis count: p = 0.99999, outlier ratio 0.5 -> 87, the timing target's case).
const std::vector<NamedConfig>& pipelines();

// A sequence of scans of one synthetic scenario with a fixed number of detections, built once and
// cached; truth[k] is the velocity of scans[k].
struct Sequence {
  std::vector<Scan> scans;
  std::vector<Eigen::Vector3d> truth;
};
const Sequence& sequence(const std::string& scenario, uint32_t detections);

// How many benchmarks failed with an exception (register_guarded); main's exit status.
inline std::atomic<int> failed_benchmarks{0};

// Registers `run(state, args...)` as `name`. An exception from its body (a data file that cannot
// be written or read, a plugin that refuses its config) fails that one benchmark with the
// message (SkipWithError) and counts it in failed_benchmarks: the other benchmarks still run, and
// the harness exits non-zero, instead of std::terminate ending the whole run without a word.
template <class Run, class... Args>
benchmark::internal::Benchmark* register_guarded(const std::string& name, Run run, Args... args) {
  return benchmark::RegisterBenchmark(name.c_str(), [run, args...](benchmark::State& state) {
    try {
      run(state, args...);
    } catch (const std::exception& e) {
      ++failed_benchmarks;
      state.SkipWithError(e.what());
    }
  });
}

inline constexpr uint32_t kDetections[] = {50, 100, 300, 1000, 3000};
inline constexpr uint32_t kScansPerSequence = 64;

// Scans per sequence(): $RAVE_BENCH_SCANS (a whole number from 1 to 100000), else
// kScansPerSequence. Fewer scans make each pass shorter, not different: ctest's
// bench.every_benchmark_runs uses 8, as it checks only that every benchmark runs. Throws
// std::invalid_argument naming the variable and what it holds when that is not such a number.
uint32_t scans_per_sequence();

}  // namespace rave::bench
