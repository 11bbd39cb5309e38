#include "lmeds.hpp"

#include <stdexcept>
#include <string>

namespace rave_template {

LmedsOptions read_options(rave::sdk::ConfigReader& config) {
  using rave::sdk::Range;
  LmedsOptions o;
  o.min_scale = config.get_double("min_scale", o.min_scale, Range::greater_than(0.0));
  o.min_sample_determinant = config.get_double("min_sample_determinant",
                                               o.min_sample_determinant, Range::at_least(0.0));
  rave::sdk::StoppingOptions& stop = o.sampling.stopping;
  stop.success_probability =
      config.get_double("success_probability", stop.success_probability, {0.0, 1.0, true, true});
  // Above 0.5 the median itself is an outlier's residual: LMedS cannot work there.
  stop.outlier_ratio =
      config.get_double("outlier_ratio", stop.outlier_ratio, Range::between(0.0, 0.5));
  stop.max_iterations = static_cast<uint32_t>(
      config.get_int("max_iterations", stop.max_iterations, Range::between(1, 1e6)));
  stop.adaptive = config.get_bool("adaptive", stop.adaptive);
  try {
    rave::sdk::validate(o.sampling);
  } catch (const std::invalid_argument& e) {
    throw rave::sdk::ConfigError(-1, e.what());
  }
  return o;
}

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
