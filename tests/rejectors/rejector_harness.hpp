// Drives a rejector through its C ABI entry points with the host's client
// (rave/plugins/client.hpp): either compiled in (the SDK's create entry of the class) or loaded
// from a built module. Shared by the rejector tests.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rave/plugin.h"
#include "rave/plugins/client.hpp"
#include "rave/scan.hpp"
#include "rave/sdk/plugin.hpp"

namespace rave::test {

using CreateFn = rave_status (*)(const rave_config*, rave_plugin_instance**, rave_create_error*);
using Config = rave::PluginConfig;

// A descriptor around a compiled-in create entry, for the client.
inline rave_plugin_descriptor rejector_descriptor(CreateFn create) {
  return {sizeof(rave_plugin_descriptor),
          RAVE_PLUGIN_KIND_OUTLIER_REJECTOR,
          "under_test",
          "0",
          "a rejector under test",
          0,
          nullptr,
          create,
          0};  // capabilities: none announced, as a 1.0 rejector
}

struct CreateOutcome {
  rave_status status = RAVE_STATUS_OK;
  std::string message;
  int32_t entry_index = -1;
};

inline CreateOutcome try_create(CreateFn create, const Config& config) {
  const rave_plugin_descriptor descriptor = rejector_descriptor(create);
  const CreateResult created = rave::try_create(descriptor, &config.view());
  return {created.status, created.message, created.entry_index};
}

using Rejection = rave::RejectResult;

inline Rejection reject(CreateFn create, const Scan& scan, int dimensions, uint64_t seed,
                        const Config& config = {},
                        const std::optional<Eigen::Vector3d>& prior = std::nullopt) {
  const rave_plugin_descriptor descriptor = rejector_descriptor(create);
  CreateResult created = rave::try_create(descriptor, &config.view());
  Rejection out;
  if (!created.ok()) {
    out.status = created.status;
    out.error = "create failed: " + created.message;
    return out;
  }
  RejectRequest request;
  request.scan = &scan;
  request.dimensions = dimensions;
  request.prior = prior;
  request.seed = seed;
  created.instance->reject(request, out);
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
