#include "plugins/mlesac/mlesac.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rave::plugins::mlesac {

void validate(const MlesacOptions& o) {
  if (!(o.sigma > 0.0) || std::isinf(o.sigma)) {
    throw std::invalid_argument("key 'sigma': expected a finite value > 0, found " +
                                std::to_string(o.sigma));
  }
  if (o.em_iterations < 1) {
    throw std::invalid_argument("key 'em_iterations': expected at least 1, found 0");
  }
  if (!(o.min_sample_determinant >= 0.0)) {
    throw std::invalid_argument("key 'min_sample_determinant': expected a value >= 0");
  }
  // Checked whether or not adaptive is on, so that a config that turns it on later stays valid.
  if (o.min_iterations > o.iterations) {
    throw std::invalid_argument("key 'min_iterations': expected at most iterations (" +
                                std::to_string(o.iterations) + "), found " +
                                std::to_string(o.min_iterations));
  }
  sdk::validate(o.sampling());
}

double outlier_span(const sdk::DopplerProblem& problem, double sigma) {
  if (problem.size() == 0) return 6.0 * sigma;
  const auto [lo, hi] = std::minmax_element(problem.doppler.begin(), problem.doppler.end());
  return std::max(*hi - *lo, 6.0 * sigma);
}

// A linear model's problem (ABI 1.1): its measurements b_i are in `doppler`, so their span
// serves as for the Doppler; absolute units (row scales with a model are not supported yet).
void Mlesac::reject_on_model(const sdk::RejectorCall& call, sdk::RejectorResult& result) const {
  if (!call.row_scale.empty()) {
    throw sdk::Error(RAVE_STATUS_INVALID_ARGUMENT,
                     "mlesac: row scales with a linear model are not supported yet");
  }
  const sdk::MlesacScore scorer{options_.sigma, outlier_span(call.problem, options_.sigma),
                                options_.em_iterations};
  const sdk::ModelEstimator estimator(call.problem, options_.min_sample_determinant);
  const auto run = sdk::run_sampling(estimator, scorer, sampling_, call.seed, call.prior_solution);
  sdk::write_rejector_result("mlesac", scorer, run, result);
}

Mlesac::Mlesac(const MlesacOptions& options) : options_(options), sampling_(options.sampling()) {
  validate(options_);
}

void Mlesac::reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) {
  sdk::require_minimal_sample("mlesac", call);
  if (call.has_model()) {
    reject_on_model(call, result);
    return;
  }
  // With the host's row scales the residuals are in units of s_i: the inlier noise is 1.
  const bool in_sigma = !call.row_scale.empty();
  if (in_sigma) sdk::scale_problem(call.problem, call.row_scale, scaled_);
  const sdk::DopplerEstimator estimator =
      in_sigma ? sdk::DopplerEstimator(scaled_, call.problem, options_.min_sample_determinant)
               : sdk::DopplerEstimator(call.problem, options_.min_sample_determinant);
  const double sigma = in_sigma ? 1.0 : options_.sigma;
  const sdk::MlesacScore scorer{sigma, outlier_span(in_sigma ? scaled_ : call.problem, sigma),
                                options_.em_iterations};
  sdk::SamplingOptions sampling = sampling_;
  sampling.modes.count = std::max(call.hypothesis_capacity, 1u);
  sampling.modes.merge_distance = 2.0 * options_.sigma;
  const auto run = sdk::run_sampling(estimator, scorer, sampling, call.seed, call.prior);
  sdk::write_rejector_result("mlesac", scorer, run, result);
  if (call.hypothesis_capacity > 0) {
    const sdk::ModeLikelihood likelihood{sigma, 3.0,
                                         in_sigma ? sdk::log_scale_sum(call.row_scale) : 0.0};
    sdk::write_rejector_modes(estimator, scorer, run, likelihood, result);
  }
}

}  // namespace rave::plugins::mlesac
