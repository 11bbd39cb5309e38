#include "lmeds.hpp"

#include <algorithm>
#include <string>
#include <type_traits>

namespace rave_template {

namespace {

// ABI 1.1 hypotheses. LMedS' scale is the majority's, so a mover's hypothesis (a minority) gets
// a band wide enough to hold the static scene too and would never stand apart from it. The
// other modes are therefore searched in the answer's own band (2.5 s) with MSAC, in a second
// sampling run with the same seed, and kept behind the LMedS answer (mode 0, as the ABI asks)
// when they are distinct: farther than merge_distance from every kept mode and sharing less
// than max_shared of their inliers with each. Every mode's consensus log-likelihood is in units
// of the answer's s, truncated at 2.5 s, so that the modes of one scan compare.
void write_modes(const rave::sdk::DopplerEstimator& estimator, const LmedsScore& score,
                 const rave::sdk::SamplingResult<Eigen::Vector3d>& answer,
                 const rave::sdk::SamplingOptions& sampling, const rave::sdk::RejectorCall& call,
                 rave::sdk::RejectorResult& result) {
  const double band = answer.score.inlier_threshold;
  const rave::sdk::ModeLikelihood likelihood{band / 2.5, 2.5, 0.0};
  rave::sdk::write_rejector_modes(estimator, score, answer, likelihood, result);
  rave::sdk::SamplingOptions in_band = sampling;
  in_band.modes.count = call.hypothesis_capacity + 1;
  const rave::sdk::MsacScore msac{band};
  const auto run = rave::sdk::run_sampling(estimator, msac, in_band, call.seed);
  const rave::sdk::ModeOptions& modes = sampling.modes;
  for (const auto& m : run.modes) {
    if (result.hypotheses.size() >= call.hypothesis_capacity) break;
    if (m.inliers.size() <= estimator.sample_size()) continue;
    const bool distinct =
        std::all_of(result.hypotheses.begin(), result.hypotheses.end(), [&](const auto& kept) {
          const Eigen::Vector3d v = kept.solution.template head<3>();
          return estimator.distance(m.model, v) >= modes.merge_distance &&
                 rave::sdk::shared_fraction(m.inliers, kept.mask) < modes.max_shared;
        });
    if (!distinct) continue;
    result.hypotheses.push_back(rave::sdk::hypothesis_of(estimator, m.model, m.inliers,
                                                         msac.reported(m.score), likelihood));
  }
}

}  // namespace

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
        // Several modes when the host has room for them (a pipeline with [selection]); a
        // linear model gets the one answer.
        using Estimator = std::decay_t<decltype(estimator)>;
        if constexpr (std::is_same_v<Estimator, rave::sdk::DopplerEstimator>) {
          if (call.hypothesis_capacity > 0 && run.model) {
            write_modes(estimator, score, run, options_.sampling, call, result);
          }
        }
      });
}

}  // namespace rave_template
