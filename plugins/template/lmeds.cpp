#include "lmeds.hpp"

#include <string>

namespace rave_template {

void Lmeds::reject(const rave::sdk::RejectorCall& call, rave::sdk::RejectorResult& result) {
  // p unknowns: the velocity's dimensions, or a linear model's n (ABI 1.1, LINEAR_MODEL).
  const auto p = static_cast<std::size_t>(call.unknowns());
  // The scale's small-sample factor 5 / (n - p) needs at least one redundant detection.
  rave::sdk::require_detections("lmeds", call, p + 1, "fit");
  const LmedsScore score{options_.min_scale};
  // with_estimator hands the generic lambda the estimator of the call's problem: the Doppler
  // one (Model = the velocity) or, when the host passed a linear model, the model's (Model = its
  // n values). The same loop and score serve both; write_rejector_result puts the estimate in
  // the velocity or the model's solution. The prior rescue of sdk::PriorOptions stays off (its
  // default): plain LMedS, so the prior is not passed.
  rave::sdk::with_estimator(
      call, options_.min_sample_determinant, [&](const auto& estimator, const auto& /*prior*/) {
        const auto run = rave::sdk::run_sampling(estimator, score, options_.sampling, call.seed);
        rave::sdk::write_rejector_result("lmeds", score, run, result);
      });
}

}  // namespace rave_template
