#include "lmeds.hpp"

#include <string>

namespace rave_template {

void Lmeds::reject(const rave::sdk::RejectorCall& call, rave::sdk::RejectorResult& result) {
  const auto p = static_cast<std::size_t>(call.dimensions);
  // The scale's small-sample factor 5 / (n - p) needs at least one redundant detection.
  if (call.problem.size() <= p) {
    throw rave::sdk::Error(RAVE_STATUS_TOO_FEW_DETECTIONS,
                           "lmeds: " + std::to_string(call.problem.size()) + " detections, a " +
                               std::to_string(call.dimensions) + "-D fit needs at least " +
                               std::to_string(p + 1));
  }
  const rave::sdk::DopplerEstimator estimator(call.problem, options_.min_sample_determinant);
  const LmedsScore score{options_.min_scale};
  // The prior rescue of sdk::PriorOptions stays off (its default): plain LMedS.
  const auto run = rave::sdk::run_sampling(estimator, score, options_.sampling, call.seed);
  rave::sdk::write_rejector_result("lmeds", score, run, result);
}

}  // namespace rave_template
