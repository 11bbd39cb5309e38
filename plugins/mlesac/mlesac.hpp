// plugins/mlesac/mlesac.hpp - MLESAC outlier rejection for Doppler ego-velocity.
//
// Torr & Zisserman, "MLESAC: A new robust estimator with application to estimating image
// geometry", CVIU 78(1), 2000: each minimal-sample hypothesis is scored by the negative
// log-likelihood of a Gaussian-inlier / uniform-outlier mixture (eq. 15),
//     -sum_i log(gamma N(e_i; 0, sigma^2) + (1 - gamma) / w),
// where e_i = doppler_i + r_i . v, w is the span (max - min) of the scan's Doppler values and
// the mixing weight gamma is estimated per hypothesis by EM (eqs. 16-18). Defaults follow the
// reference code of the RAVE paper: 300 hypotheses, sigma = 0.075 m/s.
//
// Inliers: posterior inlier probability > 0.5 under the hypothesis' own gamma, which is the
// residual bound |e| < sigma sqrt(2 log(gamma w / ((1 - gamma) sigma sqrt(2 pi)))) (chosen over
// a fixed multiple of sigma so that the bound follows how clean the scan is).
// Result: the least-squares refit on the chosen hypothesis' inliers; the mask marks the
// posterior inliers of that refit. stats.score: the best hypothesis' negative log-likelihood.
// The loop (and the prior rescue, sdk::PriorOptions) is the one of rave/sdk/sampling.hpp.
#pragma once

#include "rave/sdk/plugin.hpp"
#include "rave/sdk/sampling.hpp"

namespace rave::plugins::mlesac {

struct MlesacOptions {
  double sigma = 0.075;  // [m/s] inlier Doppler noise
  uint32_t em_iterations = 5;
  double min_sample_determinant = 1e-3;
  sdk::SamplingOptions sampling = default_sampling();

  // 300 hypotheses exactly, as the RAVE paper's code draws.
  static sdk::SamplingOptions default_sampling() {
    sdk::SamplingOptions s;
    s.stopping.adaptive = false;
    s.stopping.min_iterations = 300;
    s.stopping.max_iterations = 300;
    return s;
  }

  bool operator==(const MlesacOptions&) const = default;
};

void validate(const MlesacOptions& options);
MlesacOptions read_options(sdk::ConfigReader& config);

// The Doppler span floor: a scan whose Doppler values are (nearly) all equal would give a
// uniform outlier density above the Gaussian peak; 6 sigma keeps the mixture meaningful.
double outlier_span(const sdk::DopplerProblem& problem, double sigma);

// `iterations` is the exact hypothesis count when adaptive = false, the cap when true.
inline constexpr rave_option_info kMlesacOptions[] = {
    sdk::option(RAVE_VALUE_DOUBLE, "sigma", "0.075",
                "Standard deviation of the inlier Doppler noise [m/s], > 0."),
    sdk::option(RAVE_VALUE_INT, "iterations", "300",
                "Hypotheses drawn (exactly when adaptive = false, at most when true), in [1, 1000000]."),
    sdk::option(RAVE_VALUE_BOOL, "adaptive", "false",
                "Stop early once success_probability is reached for the best support so far."),
    sdk::option(RAVE_VALUE_DOUBLE, "success_probability", "0.99999",
                "Confidence used when adaptive = true, in (0, 1)."),
    sdk::option(RAVE_VALUE_INT, "min_iterations", "0",
                "Fewest hypotheses when adaptive = true, in [0, iterations]."),
    sdk::option(RAVE_VALUE_INT, "em_iterations", "5",
                "EM steps estimating the inlier fraction per hypothesis, in [1, 100]."),
    sdk::option(RAVE_VALUE_BOOL, "local_optimization", "false",
                "Refit each new best on its inliers and rescore."),
    sdk::option(RAVE_VALUE_INT, "lo_iterations", "5",
                "Refit-and-rescore rounds per new best, in [1, 100]."),
    sdk::option(RAVE_VALUE_DOUBLE, "min_sample_determinant", "0.001",
                "Minimal samples with a smaller |det| of their directions are skipped, >= 0."),
    sdk::option(RAVE_VALUE_DOUBLE, "prior_max_deviation", "0",
                "Prior rescue: largest distance [m/s] from the prior; 0 turns it off."),
    sdk::option(RAVE_VALUE_DOUBLE, "prior_min_support", "0.5",
                "Prior rescue: least support as a fraction of the best hypothesis', in [0, 1]."),
};

class Mlesac final : public sdk::OutlierRejector {
 public:
  explicit Mlesac(sdk::ConfigReader& config) : Mlesac(read_options(config)) {}
  explicit Mlesac(const MlesacOptions& options);

  void reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) override;

 private:
  MlesacOptions options_;
};

}  // namespace rave::plugins::mlesac
