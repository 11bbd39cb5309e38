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

// ABI 1.1 inputs of a call (the defaults: a 1.0 call).
struct CallExtras {
  const LinearModel* model = nullptr;  // a linear model instead of the Doppler model
  std::vector<double> row_scale;       // one s_i per detection, or empty
  uint32_t max_hypotheses = 0;         // a rejector's modes asked for (with their masks)
};

// Calls reject or solve on `problem` with the 1.1 inputs of `extras`. A model for a plugin
// without RAVE_CAPABILITY_LINEAR_MODEL throws the client's PluginError.
Answer call(PluginInstance& instance, const Problem& problem, const CallExtras& extras);

// The answer's estimate: the model's solution with a model, else the observable velocity.
Solution estimate(const Answer& answer, const Problem& problem, bool model);

// What validate_*_output finds wrong with an OK answer ("" when nothing).
std::string output_problem(const Answer& answer, int dimensions);

}  // namespace rave::conformance
