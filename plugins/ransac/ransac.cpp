#include "plugins/ransac/ransac.hpp"

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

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

RansacOptions read_options(sdk::ConfigReader& config) {
  using sdk::Range;
  RansacOptions o;
  o.inlier_threshold = config.get_double("inlier_threshold", o.inlier_threshold,
                                         Range::greater_than(0.0));
  sdk::StoppingOptions& stop = o.sampling.stopping;
  stop.success_probability =
      config.get_double("success_probability", stop.success_probability, {0.0, 1.0, true, true});
  stop.outlier_ratio =
      config.get_double("outlier_ratio", stop.outlier_ratio, {0.0, 1.0, false, true});
  stop.min_iterations = static_cast<uint32_t>(
      config.get_int("min_iterations", stop.min_iterations, Range::between(0, 1e6)));
  stop.max_iterations = static_cast<uint32_t>(
      config.get_int("max_iterations", stop.max_iterations, Range::between(1, 1e6)));
  stop.adaptive = config.get_bool("adaptive", stop.adaptive);
  sdk::read_local_optimization_and_prior(config, o.sampling);
  static constexpr std::array<std::string_view, 2> kScores{"count", "msac"};
  o.score = config.get_string("score", "count", kScores) == "msac" ? ScoreKind::msac
                                                                   : ScoreKind::count;
  o.min_sample_determinant = config.get_double("min_sample_determinant",
                                               o.min_sample_determinant, Range::at_least(0.0));
  try {
    validate(o);
  } catch (const std::invalid_argument& e) {
    // Cross-field checks (min_iterations <= max_iterations); no single entry to point at.
    throw sdk::ConfigError(-1, e.what());
  }
  return o;
}

Ransac::Ransac(const RansacOptions& options) : options_(options) { validate(options_); }

namespace {

template <class Scorer>
void run(const RansacOptions& options, const Scorer& scorer, const sdk::RejectorCall& call,
         sdk::RejectorResult& result) {
  const sdk::DopplerEstimator estimator(call.problem, options.min_sample_determinant);
  const auto run = sdk::run_sampling(estimator, scorer, options.sampling, call.seed, call.prior);
  sdk::write_rejector_result("ransac", scorer, run, result);
}

}  // namespace

void Ransac::reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) {
  sdk::require_minimal_sample("ransac", call);
  if (options_.score == ScoreKind::msac) {
    run(options_, sdk::MsacScore{options_.inlier_threshold}, call, result);
  } else {
    run(options_, sdk::InlierCountScore{options_.inlier_threshold}, call, result);
  }
}

}  // namespace rave::plugins::ransac
