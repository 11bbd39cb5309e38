// solver_harness.hpp - loads a built solver plugin (dlopen from RAVE_BUILD_PLUGIN_DIR) and runs
// it on a scan through the C ABI, exactly as the host does. Test-only.
#pragma once

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "rave/plugin.h"
#include "rave/scan.hpp"

namespace rave::test {

// One config value as TOML would give it.
using ConfigValue = std::variant<bool, int64_t, double, std::string>;
struct ConfigItem {
  std::string key;
  ConfigValue value;
};
using Config = std::vector<ConfigItem>;

struct SolveOutcome {
  rave_status status = RAVE_STATUS_INTERNAL_ERROR;
  std::string error;
  Eigen::Vector3d velocity = Eigen::Vector3d::Constant(NAN);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Constant(NAN);
  rave_solver_stats stats{};
};

struct CreateOutcome {
  rave_status status = RAVE_STATUS_INTERNAL_ERROR;
  std::string message;
  int32_t entry_index = -1;
};

class SolverPlugin {
 public:
  // library: "ls" for librave_ls.so; id: the descriptor's id.
  SolverPlugin(const std::string& library, const std::string& id) {
    const std::string path = std::string(RAVE_BUILD_PLUGIN_DIR) + "/librave_" + library + ".so";
    handle_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle_ == nullptr) throw std::runtime_error("dlopen " + path + ": " + dlerror());
    auto entry = reinterpret_cast<rave_plugin_entry_fn>(dlsym(handle_, RAVE_PLUGIN_ENTRY_SYMBOL));
    if (entry == nullptr) throw std::runtime_error(path + " exports no rave_plugin_entry");
    const rave_library* lib = entry();
    for (uint32_t i = 0; i < lib->plugin_count; ++i) {
      if (id == lib->plugins[i].id) descriptor_ = &lib->plugins[i];
    }
    if (descriptor_ == nullptr) throw std::runtime_error(path + " has no plugin " + id);
  }
  ~SolverPlugin() {
    if (handle_ != nullptr) dlclose(handle_);
  }
  SolverPlugin(const SolverPlugin&) = delete;
  SolverPlugin& operator=(const SolverPlugin&) = delete;

  const rave_plugin_descriptor& descriptor() const { return *descriptor_; }

  CreateOutcome try_create(const Config& config, rave_plugin_instance** out) const {
    std::vector<rave_config_entry> entries;
    for (const ConfigItem& item : config) {
      rave_config_entry e{};
      e.struct_size = sizeof e;
      e.key = item.key.c_str();
      if (const bool* b = std::get_if<bool>(&item.value)) {
        e.type = RAVE_VALUE_BOOL;
        e.int_value = *b ? 1 : 0;
      } else if (const int64_t* i = std::get_if<int64_t>(&item.value)) {
        e.type = RAVE_VALUE_INT;
        e.int_value = *i;
      } else if (const double* d = std::get_if<double>(&item.value)) {
        e.type = RAVE_VALUE_DOUBLE;
        e.double_value = *d;
      } else {
        e.type = RAVE_VALUE_STRING;
        e.string_value = std::get<std::string>(item.value).c_str();
      }
      entries.push_back(e);
    }
    rave_config cfg{sizeof(rave_config), static_cast<uint32_t>(entries.size()),
                    entries.empty() ? nullptr : entries.data()};
    char message[512] = {0};
    rave_create_error error{sizeof(rave_create_error), sizeof message, message, -1};
    CreateOutcome outcome;
    outcome.status = descriptor_->create(&cfg, out, &error);
    outcome.message = message;
    outcome.entry_index = error.entry_index;
    return outcome;
  }

  // Solves `scan` with a fresh instance made from `config`; fails the test if create fails.
  SolveOutcome solve(const Config& config, const Scan& scan, int dimensions,
                     const Eigen::Vector3d& initial_velocity,
                     const std::vector<uint8_t>* inlier_mask = nullptr,
                     const std::vector<double>* weights = nullptr) const {
    rave_plugin_instance* instance = nullptr;
    const CreateOutcome created = try_create(config, &instance);
    SolveOutcome outcome;
    if (created.status != RAVE_STATUS_OK) {
      ADD_FAILURE() << descriptor_->id << ": create failed: " << created.message;
      outcome.status = created.status;
      outcome.error = created.message;
      return outcome;
    }
    rave_solver_input input{};
    input.struct_size = sizeof input;
    input.dimensions = static_cast<uint32_t>(dimensions);
    input.detections = scan.view();
    input.inlier_mask = inlier_mask != nullptr ? inlier_mask->data() : nullptr;
    input.weights = weights != nullptr ? weights->data() : nullptr;
    for (int k = 0; k < 3; ++k) input.initial_velocity[k] = initial_velocity(k);
    rave_solver_output output{};
    output.struct_size = sizeof output;
    outcome.stats.struct_size = sizeof outcome.stats;
    outcome.status = instance->solve(instance, &input, &output, &outcome.stats);
    outcome.error = instance->last_error(instance);
    for (int r = 0; r < 3; ++r) {
      outcome.velocity(r) = output.velocity[r];
      for (int c = 0; c < 3; ++c) outcome.covariance(r, c) = output.covariance[3 * r + c];
    }
    instance->destroy(instance);
    return outcome;
  }

 private:
  void* handle_ = nullptr;
  const rave_plugin_descriptor* descriptor_ = nullptr;
};

}  // namespace rave::test
