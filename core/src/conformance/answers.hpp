// One call of a plugin under test, whatever its kind, through the host's client.
#pragma once

#include <optional>
#include <string>

#include "problems.hpp"
#include "rave/plugins/client.hpp"
#include "rave/plugins/validate.hpp"

namespace rave::conformance {

struct Answer {
  rave_plugin_kind kind = RAVE_PLUGIN_KIND_SOLVER;
  RejectResult rejection;  // for a rejector
  SolveResult solution;    // for a solver

  rave_status status() const { return is_rejector() ? rejection.status : solution.status; }
  const std::string& error() const { return is_rejector() ? rejection.error : solution.error; }
  Eigen::Vector3d velocity() const {
    return is_rejector() ? rejection.velocity : solution.velocity;
  }
  bool is_rejector() const { return kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR; }
  // Same status and the same bits in every output and statistic.
  bool same_bits(const Answer& other) const;
};

// Calls reject or solve on `problem`. `mask_capacity` below the count and `dimensions` other
// than the problem's test the plugin's argument checks.
Answer call(PluginInstance& instance, const Problem& problem,
            std::optional<uint32_t> mask_capacity = std::nullopt, int dimensions = 0);

// What validate_*_output finds wrong with an OK answer ("" when nothing).
std::string output_problem(const Answer& answer, int dimensions);

}  // namespace rave::conformance
