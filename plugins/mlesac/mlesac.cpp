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

Mlesac::Mlesac(const MlesacOptions& options) : options_(options), sampling_(options.sampling()) {
  validate(options_);
}

void Mlesac::reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) {
  sdk::require_minimal_sample("mlesac", call);
  // With a linear model `doppler` holds its measurements b_i: their span, as for the Doppler.
  const sdk::MlesacScore scorer{options_.sigma, outlier_span(call.problem, options_.sigma),
                                options_.em_iterations};
  sdk::with_estimator(call, options_.min_sample_determinant,
                      [&](const auto& estimator, const auto& prior) {
                        const auto run =
                            sdk::run_sampling(estimator, scorer, sampling_, call.seed, prior);
                        sdk::write_rejector_result("mlesac", scorer, run, result);
                      });
}

}  // namespace rave::plugins::mlesac
