#include "plugins/ransac/ransac.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rave::plugins::ransac {

void validate(const RansacOptions& o) {
  if (!(o.inlier_threshold > 0.0) || std::isinf(o.inlier_threshold)) {
    throw std::invalid_argument("key 'inlier_threshold': expected a finite value > 0, found " +
                                std::to_string(o.inlier_threshold));
  }
  if (!(o.min_sample_determinant >= 0.0)) {
    throw std::invalid_argument("key 'min_sample_determinant': expected a value >= 0, found " +
                                std::to_string(o.min_sample_determinant));
  }
  sdk::validate(o.sampling);
}

Ransac::Ransac(const RansacOptions& options) : options_(options) { validate(options_); }

namespace {

template <class Scorer>
void run(const RansacOptions& options, const sdk::DopplerEstimator& estimator,
         const Scorer& scorer, const sdk::ModeLikelihood& likelihood,
         const sdk::RejectorCall& call, sdk::RejectorResult& result) {
  sdk::SamplingOptions sampling = options.sampling;
  sampling.modes.count = std::max(call.max_hypotheses, 1u);
  const auto run = sdk::run_sampling(estimator, scorer, sampling, call.seed, call.prior);
  sdk::write_rejector_result("ransac", scorer, run, result);
  if (call.max_hypotheses > 0) sdk::write_rejector_modes(estimator, scorer, run, likelihood, result);
}

template <class Scorer>
void run_with_threshold(const RansacOptions& options, const sdk::DopplerEstimator& estimator,
                        double threshold, const sdk::ModeLikelihood& likelihood,
                        const sdk::RejectorCall& call, sdk::RejectorResult& result) {
  run(options, estimator, Scorer{threshold}, likelihood, call, result);
}

}  // namespace

void Ransac::reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) {
  sdk::require_minimal_sample("ransac", call);
  const bool in_sigma = options_.threshold_sigma > 0.0 && !call.row_scale.empty();
  if (in_sigma) sdk::scale_problem(call.problem, call.row_scale, scaled_);
  const sdk::DopplerEstimator estimator =
      in_sigma ? sdk::DopplerEstimator(scaled_, call.problem, options_.min_sample_determinant)
               : sdk::DopplerEstimator(call.problem, options_.min_sample_determinant);
  const double threshold = in_sigma ? options_.threshold_sigma : options_.inlier_threshold;
  const sdk::ModeLikelihood likelihood{in_sigma ? 1.0 : options_.inlier_threshold / 3.0,
                                       in_sigma ? options_.threshold_sigma : 3.0,
                                       in_sigma ? sdk::log_scale_sum(call.row_scale) : 0.0};
  if (options_.score == ScoreKind::msac) {
    run_with_threshold<sdk::MsacScore>(options_, estimator, threshold, likelihood, call, result);
  } else {
    run_with_threshold<sdk::InlierCountScore>(options_, estimator, threshold, likelihood, call,
                                              result);
  }
}

}  // namespace rave::plugins::ransac
