// Shared by the benchmark files: the plugin registry, the pipelines and the prebuilt scans.
#pragma once

#include <cstdint>
#include <string>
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

inline constexpr uint32_t kDetections[] = {50, 100, 300, 1000, 3000};
inline constexpr uint32_t kScansPerSequence = 64;

}  // namespace rave::bench
