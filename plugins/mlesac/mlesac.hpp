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
// ABI 1.1: with the host's per-detection scales s_i (row_scale) every residual is in units of
// s_i, so the inlier noise is 1 (sigma is then unused) and refits are weighted by 1 / s_i^2;
// asked for several hypotheses it returns the distinct modes of sdk::ModeOptions (two closer
// than 2 sigma are one), each with its covariance and consensus log-likelihood.
#pragma once

#include "rave/sdk/plugin.hpp"
#include "rave/sdk/sampling.hpp"

namespace rave::plugins::mlesac {

// One field per key. The stopping rule is kept as the keys say it (`iterations` is the exact
// hypothesis count when adaptive = false, the cap when true) and turned into the sampling loop's
// options by sampling().
struct MlesacOptions {
  double sigma = 0.075;       // [m/s] inlier Doppler noise
  uint32_t iterations = 300;  // the RAVE paper's code draws 300 hypotheses exactly
  bool adaptive = false;
  double success_probability = 0.99999;
  uint32_t min_iterations = 0;  // when adaptive
  uint32_t em_iterations = 5;
  sdk::LocalOptimizationOptions local_optimization;
  double min_sample_determinant = 1e-3;
  sdk::PriorOptions prior;

  // A fixed count is min = max = iterations: the loop's count then ignores the confidence.
  sdk::SamplingOptions sampling() const {
    sdk::SamplingOptions s;
    s.stopping.adaptive = adaptive;
    s.stopping.success_probability = success_probability;
    s.stopping.max_iterations = iterations;
    s.stopping.min_iterations = adaptive ? min_iterations : iterations;
    s.local_optimization = local_optimization;
    s.prior = prior;
    return s;
  }

  bool operator==(const MlesacOptions&) const = default;
};

// Throws std::invalid_argument naming the bad field by its config key.
void validate(const MlesacOptions& options);

// The Doppler span floor: a scan whose Doppler values are (nearly) all equal would give a
// uniform outlier density above the Gaussian peak; 6 sigma keeps the mixture meaningful.
double outlier_span(const sdk::DopplerProblem& problem, double sigma);

// Every key of the plugin: its field in MlesacOptions (whose initializer is the default), type,
// range and help; read() ends with validate().
inline const sdk::OptionTable<MlesacOptions> kMlesacOptions{
    {
        sdk::option("sigma", &MlesacOptions::sigma, sdk::Range::greater_than(0.0),
                    "Standard deviation of the inlier Doppler noise [m/s], > 0."),
        sdk::option("iterations", &MlesacOptions::iterations, sdk::Range::between(1, 1e6),
                    "Hypotheses drawn (exactly when adaptive = false, at most when true), in [1, "
                    "1000000]."),
        sdk::option("adaptive", &MlesacOptions::adaptive,
                    "Stop early once success_probability is reached for the best support so far."),
        sdk::option("success_probability", &MlesacOptions::success_probability,
                    {0.0, 1.0, true, true}, "Confidence used when adaptive = true, in (0, 1)."),
        sdk::option("min_iterations", &MlesacOptions::min_iterations, sdk::Range::between(0, 1e6),
                    "Fewest hypotheses when adaptive = true, in [0, iterations]."),
        sdk::option("em_iterations", &MlesacOptions::em_iterations, sdk::Range::between(1, 100),
                    "EM steps estimating the inlier fraction per hypothesis, in [1, 100]."),
        sdk::option(
            "local_optimization",
            sdk::path(&MlesacOptions::local_optimization, &sdk::LocalOptimizationOptions::enabled),
            "Refit each new best on its inliers and rescore."),
        sdk::option("lo_iterations",
                    sdk::path(&MlesacOptions::local_optimization,
                              &sdk::LocalOptimizationOptions::iterations),
                    sdk::Range::between(1, 100),
                    "Refit-and-rescore rounds per new best, in [1, 100]."),
        sdk::option("min_sample_determinant", &MlesacOptions::min_sample_determinant,
                    sdk::Range::at_least(0.0),
                    "Minimal samples with a smaller |det| of their directions are skipped, >= 0."),
        sdk::option("prior_max_deviation",
                    sdk::path(&MlesacOptions::prior, &sdk::PriorOptions::max_deviation),
                    sdk::Range::at_least(0.0),
                    "Prior rescue: largest distance [m/s] from the prior; 0 turns it off."),
        sdk::option(
            "prior_min_support", sdk::path(&MlesacOptions::prior, &sdk::PriorOptions::min_support),
            sdk::Range::between(0.0, 1.0),
            "Prior rescue: least support as a fraction of the best hypothesis', in [0, 1]."),
    },
    &validate};

class Mlesac final : public sdk::OutlierRejector {
 public:
  static constexpr rave_capabilities capabilities =
      RAVE_CAPABILITY_LINEAR_MODEL | RAVE_CAPABILITY_ROW_SCALE | RAVE_CAPABILITY_HYPOTHESES;

  explicit Mlesac(sdk::ConfigReader& config) : Mlesac(kMlesacOptions.read(config)) {}
  explicit Mlesac(const MlesacOptions& options);

  void reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) override;

 private:
  void reject_on_model(const sdk::RejectorCall& call, sdk::RejectorResult& result) const;

  MlesacOptions options_;
  sdk::DopplerProblem scaled_;     // the call's problem in units of its row scales (scratch)
  sdk::SamplingOptions sampling_;  // options_.sampling(), made once
};

}  // namespace rave::plugins::mlesac
