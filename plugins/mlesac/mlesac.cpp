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
  sdk::validate(o.sampling);
}

MlesacOptions read_options(sdk::ConfigReader& config) {
  using sdk::Range;
  MlesacOptions o;
  o.sigma = config.get_double("sigma", o.sigma, Range::greater_than(0.0));
  sdk::StoppingOptions& stop = o.sampling.stopping;
  const auto iterations =
      static_cast<uint32_t>(config.get_int("iterations", 300, Range::between(1, 1e6)));
  stop.adaptive = config.get_bool("adaptive", false);
  stop.success_probability =
      config.get_double("success_probability", stop.success_probability, {0.0, 1.0, true, true});
  const auto min_iterations =
      static_cast<uint32_t>(config.get_int("min_iterations", 0, Range::between(0, 1e6)));
  stop.max_iterations = iterations;
  // A fixed count is min = max = iterations: the loop's count then ignores the confidence.
  stop.min_iterations = stop.adaptive ? min_iterations : iterations;
  if (min_iterations > iterations) {
    throw sdk::ConfigError(-1, "key 'min_iterations': expected at most iterations (" +
                                   std::to_string(iterations) + "), found " +
                                   std::to_string(min_iterations));
  }
  o.em_iterations =
      static_cast<uint32_t>(config.get_int("em_iterations", o.em_iterations, Range::between(1, 100)));
  sdk::read_local_optimization_and_prior(config, o.sampling);
  o.min_sample_determinant = config.get_double("min_sample_determinant",
                                               o.min_sample_determinant, Range::at_least(0.0));
  try {
    validate(o);
  } catch (const std::invalid_argument& e) {
    throw sdk::ConfigError(-1, e.what());
  }
  return o;
}

double outlier_span(const sdk::DopplerProblem& problem, double sigma) {
  if (problem.size() == 0) return 6.0 * sigma;
  const auto [lo, hi] = std::minmax_element(problem.doppler.begin(), problem.doppler.end());
  return std::max(*hi - *lo, 6.0 * sigma);
}

Mlesac::Mlesac(const MlesacOptions& options) : options_(options) { validate(options_); }

void Mlesac::reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) {
  sdk::require_minimal_sample("mlesac", call);
  const sdk::DopplerEstimator estimator(call.problem, options_.min_sample_determinant);
  const sdk::MlesacScore scorer{options_.sigma, outlier_span(call.problem, options_.sigma),
                                options_.em_iterations};
  const auto run = sdk::run_sampling(estimator, scorer, options_.sampling, call.seed, call.prior);
  sdk::write_rejector_result("mlesac", scorer, run, result);
}

}  // namespace rave::plugins::mlesac
