#include "plugins/ransac/ransac.hpp"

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
void run(const RansacOptions& options, const Scorer& scorer, const sdk::RejectorCall& call,
         sdk::RejectorResult& result) {
  sdk::with_estimator(call, options.min_sample_determinant,
                      [&](const auto& estimator, const auto& prior) {
                        const auto run = sdk::run_sampling(estimator, scorer, options.sampling,
                                                           call.seed, prior);
                        sdk::write_rejector_result("ransac", scorer, run, result);
                      });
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
