// Drives a rejector through its C ABI entry points: either compiled in (the SDK's create entry
// of the class) or loaded from a built module. Shared by the rejector tests.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "rave/plugin.h"
#include "rave/scan.hpp"
#include "rave/sdk/plugin.hpp"

namespace rave::test {

using CreateFn = rave_status (*)(const rave_config*, rave_plugin_instance**, rave_create_error*);

// A config whose entries own their strings.
class Config {
 public:
  Config& set(const std::string& key, double v) { return add(key, RAVE_VALUE_DOUBLE, 0, v, ""); }
  Config& set(const std::string& key, int v) { return add(key, RAVE_VALUE_INT, v, 0, ""); }
  Config& set(const std::string& key, bool v) { return add(key, RAVE_VALUE_BOOL, v, 0, ""); }
  Config& set(const std::string& key, const char* v) { return add(key, RAVE_VALUE_STRING, 0, 0, v); }

  rave_config view() const {
    return {sizeof(rave_config), static_cast<uint32_t>(entries_.size()),
            entries_.empty() ? nullptr : entries_.data()};
  }

 private:
  Config& add(const std::string& key, rave_value_type type, int64_t i, double d,
              const std::string& s) {
    const std::string& k = strings_.emplace_back(key);
    const std::string& v = strings_.emplace_back(s);
    entries_.push_back({sizeof(rave_config_entry), type, k.c_str(), i, d,
                        type == RAVE_VALUE_STRING ? v.c_str() : nullptr});
    return *this;
  }
  std::deque<std::string> strings_;  // stable addresses
  std::vector<rave_config_entry> entries_;
};

struct CreateOutcome {
  rave_status status = RAVE_STATUS_OK;
  std::string message;
  int32_t entry_index = -1;
};

inline CreateOutcome try_create(CreateFn create, const Config& config) {
  char buffer[512] = {};
  rave_create_error error{sizeof(rave_create_error), sizeof buffer, buffer, -1};
  rave_plugin_instance* instance = nullptr;
  const rave_config c = config.view();
  CreateOutcome out;
  out.status = create(&c, &instance, &error);
  out.message = buffer;
  out.entry_index = error.entry_index;
  if (instance != nullptr) instance->destroy(instance);
  return out;
}

struct Rejection {
  rave_status status = RAVE_STATUS_OK;
  std::string error;
  Eigen::Vector3d velocity = Eigen::Vector3d::Constant(NAN);
  std::vector<uint8_t> mask;
  rave_rejector_stats stats{};
};

inline Rejection reject(CreateFn create, const Scan& scan, int dimensions, uint64_t seed,
                        const Config& config = {},
                        const std::optional<Eigen::Vector3d>& prior = std::nullopt) {
  Rejection out;
  rave_plugin_instance* instance = nullptr;
  const rave_config c = config.view();
  out.status = create(&c, &instance, nullptr);
  if (out.status != RAVE_STATUS_OK) {
    out.error = "create failed";
    return out;
  }
  rave_rejector_input input{};
  input.struct_size = sizeof input;
  input.dimensions = static_cast<uint32_t>(dimensions);
  input.detections = scan.view();
  input.has_prior = prior ? 1u : 0u;
  if (prior) {
    for (int k = 0; k < 3; ++k) input.prior_velocity[k] = (*prior)(k);
  }
  input.seed = seed;
  out.mask.assign(scan.size(), 2);  // neither 0 nor 1: a flag left unwritten shows
  rave_rejector_output output{};
  output.struct_size = sizeof output;
  output.mask_capacity = static_cast<uint32_t>(out.mask.size());
  output.inlier_mask = out.mask.data();
  out.stats.struct_size = sizeof out.stats;
  out.status = instance->reject(instance, &input, &output, &out.stats);
  out.error = instance->last_error(instance);
  out.velocity = Eigen::Vector3d(output.velocity[0], output.velocity[1], output.velocity[2]);
  instance->destroy(instance);
  return out;
}

// Least squares on the detections flagged in `mask` (the "+LS" of the accuracy tests and the
// oracle when mask = the true inlier labels).
inline Eigen::Vector3d least_squares(const Scan& scan, int dimensions,
                                     const std::vector<uint8_t>& mask) {
  const rave_detections d = scan.view();
  const sdk::DopplerProblem p = sdk::make_problem(d, dimensions);
  sdk::NormalEquations ne;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (mask[i] == 1) ne.add(p, i);
  }
  return sdk::solve_normal_equations(ne, dimensions).value_or(Eigen::Vector3d::Constant(NAN));
}

}  // namespace rave::test
