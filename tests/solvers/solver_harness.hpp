// solver_harness.hpp - loads a built solver plugin (from RAVE_BUILD_PLUGIN_DIR, with the host's
// PluginLibrary) and runs it on a scan through the host's client (rave/plugins/client.hpp),
// exactly as the pipeline does. Test-only.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "rave/loader.hpp"
#include "rave/plugins/client.hpp"
#include "rave/scan.hpp"
#include "rave/synthetic.hpp"

namespace rave::test {

// One config value as TOML would give it.
using ConfigValue = std::variant<bool, int64_t, double, std::string>;
struct ConfigItem {
  std::string key;
  ConfigValue value;
};
using Config = std::vector<ConfigItem>;

using SolveOutcome = rave::SolveResult;

struct CreateOutcome {
  rave_status status = RAVE_STATUS_INTERNAL_ERROR;
  std::string message;
  int32_t entry_index = -1;
  bool refused_but_set_out = false;  // refused and still wrote *out
};

inline rave::PluginConfig plugin_config(const Config& config) {
  rave::PluginConfig out;
  for (const ConfigItem& item : config) {
    std::visit([&](const auto& value) { out.set(item.key, value); }, item.value);
  }
  return out;
}

class SolverPlugin {
 public:
  // library: "ls" for librave_ls.so; id: the descriptor's id.
  SolverPlugin(const std::string& library, const std::string& id)
      : library_(std::string(RAVE_BUILD_PLUGIN_DIR) + "/librave_" + library + ".so") {
    const rave_library* table = library_.entry()();
    for (uint32_t i = 0; i < table->plugin_count; ++i) {
      if (id == table->plugins[i].id) descriptor_ = &table->plugins[i];
    }
    if (descriptor_ == nullptr)
      throw std::runtime_error(library_.file().string() + " has no plugin " + id);
  }

  const rave_plugin_descriptor& descriptor() const { return *descriptor_; }

  // create's answer to `config`; an instance it makes is destroyed at once.
  CreateOutcome try_create(const Config& config) const {
    const CreateResult created = rave::try_create(*descriptor_, &plugin_config(config).view());
    return {created.status, created.message, created.entry_index, created.refused_but_set_out};
  }

  // Solves `scan` with a fresh instance made from `config`; fails the test if create fails.
  SolveOutcome solve(const Config& config, const Scan& scan, int dimensions,
                     const Eigen::Vector3d& initial_velocity,
                     const std::vector<uint8_t>* inlier_mask = nullptr,
                     const std::vector<double>* weights = nullptr) const {
    CreateResult created = rave::try_create(*descriptor_, &plugin_config(config).view());
    SolveOutcome outcome;
    if (!created.ok()) {
      ADD_FAILURE() << descriptor_->id << ": create failed: " << created.message;
      outcome.status = created.status;
      outcome.error = created.message;
      return outcome;
    }
    SolveRequest request;
    request.scan = &scan;
    request.dimensions = dimensions;
    if (inlier_mask != nullptr) request.inlier_mask = *inlier_mask;
    if (weights != nullptr) request.weights = *weights;
    request.initial_velocity = initial_velocity;
    created.instance->solve(request, outcome);
    return outcome;
  }

 private:
  rave::PluginLibrary library_;
  const rave_plugin_descriptor* descriptor_ = nullptr;
};

// A synthetic scan of `detections` detections: Doppler noise `noise` [m/s], a share `outliers` of
// them outliers.
inline rave::synthetic::LabeledScan scan_of(int dimensions, double noise, double outliers,
                                            uint64_t seed, uint32_t detections = 200) {
  rave::synthetic::ScanSpec spec;
  spec.detections = detections;
  spec.dimensions = dimensions;
  spec.doppler_noise = noise;
  spec.outlier_fraction = outliers;
  spec.seed = seed;
  return rave::synthetic::make_scan(spec);
}

}  // namespace rave::test
