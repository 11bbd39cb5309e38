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
void run(const RansacOptions& options, const sdk::DopplerEstimator& estimator, const Scorer& scorer,
         const sdk::ModeLikelihood& likelihood, const sdk::RejectorCall& call,
         sdk::RejectorResult& result) {
  sdk::SamplingOptions sampling = options.sampling;
  sampling.modes.count = std::max(call.hypothesis_capacity, 1u);
  const auto run = sdk::run_sampling(estimator, scorer, sampling, call.seed, call.prior);
  sdk::write_rejector_result("ransac", scorer, run, result);
  if (call.hypothesis_capacity > 0)
    sdk::write_rejector_modes(estimator, scorer, run, likelihood, result);
}

template <class Scorer>
void run_with_threshold(const RansacOptions& options, const sdk::DopplerEstimator& estimator,
                        double threshold, const sdk::ModeLikelihood& likelihood,
                        const sdk::RejectorCall& call, sdk::RejectorResult& result) {
  run(options, estimator, Scorer{threshold}, likelihood, call, result);
}

// A linear model's problem (ABI 1.1): the same loop over its rows, in absolute units.
template <class Scorer>
void run_on_model(const RansacOptions& options, const Scorer& scorer, const sdk::RejectorCall& call,
                  sdk::RejectorResult& result) {
  const sdk::ModelEstimator estimator(call.problem, options.min_sample_determinant);
  const auto run =
      sdk::run_sampling(estimator, scorer, options.sampling, call.seed, call.prior_solution);
  sdk::write_rejector_result("ransac", scorer, run, result);
}

}  // namespace

void Ransac::reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) {
  sdk::require_minimal_sample("ransac", call);
  if (call.has_model()) {
    if (!call.row_scale.empty()) {
      throw sdk::Error(RAVE_STATUS_INVALID_ARGUMENT,
                       "ransac: row scales with a linear model are not supported yet (give "
                       "either, or use inlier_threshold without scales)");
    }
    if (options_.score == ScoreKind::msac) {
      run_on_model(options_, sdk::MsacScore{options_.inlier_threshold}, call, result);
    } else {
      run_on_model(options_, sdk::InlierCountScore{options_.inlier_threshold}, call, result);
    }
    return;
  }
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
