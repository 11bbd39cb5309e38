// lmeds.hpp - least median of squares (LMedS) outlier rejection for Doppler ego-velocity.
//
// This folder is the template for a new rave plugin: copy it, rename it and replace the
// estimator (see docs/writing-a-plugin.md). It builds against the *installed* rave package only
// (find_package(rave)), the way an outside author's plugin does.
//
// The estimator: Rousseeuw, "Least median of squares regression", JASA 79(388), 1984.
//  - Objective: the velocity v minimising med_i e_i^2 over the residuals e_i = doppler_i + r_i.v
//    (Rousseeuw 1984, eq. 1.5). Its breakdown point is 50%: up to half of the detections may be
//    moving objects or clutter. Here the median is the order statistic e^2_(floor(n/2)+1)
//    (0-based index n/2): the middle one for odd n, the upper middle one for even n.
//  - Search: as in Rousseeuw's PROGRESS, the minimum is searched over the exact fits of random
//    minimal subsets (p = dimensions detections); the number of subsets m solves
//    1 - (1 - (1 - e)^p)^m >= P for the assumed outlier ratio e (Rousseeuw & Leroy, "Robust
//    Regression and Outlier Detection", 1987, ch. 5, eq. 1.3), or is updated from the support of
//    the best subset so far (adaptive). The loop is rave's sdk::run_sampling; LMedS is only a
//    scoring policy (LmedsScore) plugged into it.
//  - Inliers: the robust scale s = 1.4826 (1 + 5 / (n - p)) sqrt(med e^2) (Rousseeuw & Leroy
//    1987, eq. 5.1.20; 1.4826 = 1 / Phi^-1(0.75) makes s consistent for Gaussian noise, the
//    factor 1 + 5/(n - p) corrects small samples). A detection is an inlier when |e| < 2.5 s.
//    s is floored at `min_scale` so that noise-free data still has inliers.
//  - Result: the least-squares refit on the inliers of the best subset (the "reweighted least
//    squares" step of Rousseeuw & Leroy, eq. 5.1.23, with 0/1 weights), and the inliers of that
//    refit under its own scale.
// stats.score: med e^2 of the best subset [m^2/s^2]. stats.iterations: subsets drawn.
//
// ABI 1.1: the plugin announces RAVE_CAPABILITY_LINEAR_MODEL (Lmeds::capabilities), so the host
// may pass the rows of a linear model (e.g. a rig of radars solving for the vehicle's motion)
// instead of the Doppler model: the residuals are then b_i + a_i . x over n unknowns and the
// subsets have n rows. The same loop and score serve both (lmeds.cpp, sdk::with_estimator).
// It also announces RAVE_CAPABILITY_HYPOTHESES: asked for several, it returns the scan's distinct
// modes (the Doppler model only), which a pipeline with [selection] chooses among over time.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "rave/sdk/plugin.hpp"
#include "rave/sdk/sampling.hpp"

namespace rave_template {

struct LmedsOptions {
  // Floor of the robust scale s [m/s], > 0: without it an exact fit (med e^2 = 0) has no inliers.
  double min_scale = 0.005;
  // |det| of a subset's direction matrix below this: the subset is degenerate and skipped.
  double min_sample_determinant = 1e-3;
  // Classic LMedS draws a fixed number of subsets for an assumed 50% of outliers.
  rave::sdk::SamplingOptions sampling = [] {
    rave::sdk::SamplingOptions s;
    s.stopping.success_probability = 0.99999;
    s.stopping.outlier_ratio = 0.5;
    s.stopping.max_iterations = 1000;
    s.stopping.adaptive = false;
    return s;
  }();
};

// Rousseeuw & Leroy's robust scale from the median squared residual of n residuals and p
// unknowns (n > p).
inline double robust_scale(double median_squared, uint32_t n, uint32_t p) {
  return 1.4826 * (1.0 + 5.0 / static_cast<double>(n - p)) * std::sqrt(median_squared);
}

// The LMedS scoring policy for sdk::run_sampling: cost = med e^2, inliers |e| < 2.5 s.
// Requires num_data() > sample_size() (checked by the rejector before the loop).
struct LmedsScore {
  double min_scale = 0.005;

  template <class E>
  rave::sdk::Score operator()(const E& estimator, const typename E::Model& model) const {
    const uint32_t n = estimator.num_data();
    // thread_local would be a hidden shared cache; a per-call vector keeps instances independent.
    std::vector<double> squared(n);
    for (uint32_t i = 0; i < n; ++i) {
      const double e = estimator.residual(i, model);
      squared[i] = e * e;
    }
    auto middle = squared.begin() + n / 2;
    std::nth_element(squared.begin(), middle, squared.end());
    const double median = *middle;
    const double scale = std::max(robust_scale(median, n, estimator.sample_size()), min_scale);
    const double threshold = 2.5 * scale;
    uint32_t support = 0;
    for (uint32_t i = 0; i < n; ++i) {
      support += std::abs(estimator.residual(i, model)) < threshold;
    }
    return {median, support, threshold};
  }
  double reported(const rave::sdk::Score& s) const { return s.cost; }
};

// The rules between the sampling keys (min_iterations <= max_iterations, ...).
inline void validate(const LmedsOptions& o) { rave::sdk::validate(o.sampling); }

// Every key of the plugin, declared once: its field in LmedsOptions (whose initializer is the
// default), its range and its help. kLmedsOptions.read(config) fills an LmedsOptions (errors name
// the key), and the descriptor lists kLmedsOptions with each default written from the struct.
inline const rave::sdk::OptionTable<LmedsOptions> kLmedsOptions{
    {
        rave::sdk::option("min_scale", &LmedsOptions::min_scale,
                          rave::sdk::Range::greater_than(0.0),
                          "Floor of the robust scale s [m/s]; inliers have |e| < 2.5 s, > 0."),
        rave::sdk::option("min_sample_determinant", &LmedsOptions::min_sample_determinant,
                          rave::sdk::Range::at_least(0.0),
                          "Subsets whose direction matrix has a smaller |det| are skipped, >= 0."),
        rave::sdk::option(
            "success_probability",
            rave::sdk::path(&LmedsOptions::sampling, &rave::sdk::SamplingOptions::stopping,
                            &rave::sdk::StoppingOptions::success_probability),
            {0.0, 1.0, true, true},
            "Probability that at least one subset is outlier-free, in (0, 1)."),
        // Above 0.5 the median itself is an outlier's residual: LMedS cannot work there.
        rave::sdk::option(
            "outlier_ratio",
            rave::sdk::path(&LmedsOptions::sampling, &rave::sdk::SamplingOptions::stopping,
                            &rave::sdk::StoppingOptions::outlier_ratio),
            rave::sdk::Range::between(0.0, 0.5),
            "Assumed outlier ratio that sets the subset count, in [0, 0.5]."),
        rave::sdk::option(
            "max_iterations",
            rave::sdk::path(&LmedsOptions::sampling, &rave::sdk::SamplingOptions::stopping,
                            &rave::sdk::StoppingOptions::max_iterations),
            rave::sdk::Range::between(1, 1e6), "Most subsets drawn, in [1, 1000000]."),
        rave::sdk::option(
            "adaptive",
            rave::sdk::path(&LmedsOptions::sampling, &rave::sdk::SamplingOptions::stopping,
                            &rave::sdk::StoppingOptions::adaptive),
            "Update the subset count from the best subset's inlier support."),
    },
    &validate};

class Lmeds final : public rave::sdk::OutlierRejector {
 public:
  // What the plugin serves beyond ABI 1.0: linear-model rows (a rig's body motion, ...) and
  // several hypotheses per scan. The SDK copies this into the descriptor and refuses a model to a
  // class that does not announce it; `rave plugin-check` holds the plugin to both.
  static constexpr rave_capabilities capabilities =
      RAVE_CAPABILITY_LINEAR_MODEL | RAVE_CAPABILITY_HYPOTHESES;

  explicit Lmeds(rave::sdk::ConfigReader& config) : options_(kLmedsOptions.read(config)) {}
  explicit Lmeds(const LmedsOptions& options) : options_(options) {}

  void reject(const rave::sdk::RejectorCall& call, rave::sdk::RejectorResult& result) override;

 private:
  LmedsOptions options_;
};

}  // namespace rave_template
