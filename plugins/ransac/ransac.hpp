// plugins/ransac/ransac.hpp - RANSAC / MSAC outlier rejection for Doppler ego-velocity.
//
// RANSAC: Fischler & Bolles, "Random sample consensus", CACM 24(6), 1981, applied to radar
// Doppler as in Kellner et al., "Instantaneous ego-motion estimation using Doppler radar",
// ITSC 2013 (minimal sample of 2 detections in 2-D, 3 in 3-D; residual e = doppler + r . v).
// Scores: inlier count, or MSAC's truncated quadratic (Torr & Zisserman, CVIU 2000, eq. 7).
// Optional LO-RANSAC (Chum, Matas, Kittler, DAGM 2003) and the prior rescue of
// sdk::PriorOptions. The sampling loop and the scores live in rave/sdk/sampling.hpp; this unit
// only maps options and results.
//
// Result: the velocity is the least-squares refit on the inliers of the chosen hypothesis, and
// the mask marks the inliers (|e| < inlier_threshold) of that refit.
// ABI 1.1: with per-detection scales s_i from the host (row_scale),
// every residual is scored in units of s_i (inlier: |e_i| < threshold_sigma s_i; refits weighted
// by 1 / s_i^2; threshold_sigma = 0 ignores the scales); inlier_threshold is then unused. Asked for
// several hypotheses, it returns the distinct modes of sdk::ModeOptions, each with its covariance
// and consensus log-likelihood (sdk::ModeLikelihood: the unit is s_i, or inlier_threshold / 3
// without scales). stats.score: the inlier count of the best hypothesis for score = "count", its
// MSAC cost sum_i min(e_i^2, t^2) [m^2/s^2] for score = "msac". stats.iterations: minimal samples
// drawn.
#pragma once

#include "rave/sdk/plugin.hpp"
#include "rave/sdk/sampling.hpp"

namespace rave::plugins::ransac {

enum class ScoreKind { count, msac };

struct RansacOptions {
  double inlier_threshold = 0.15;  // [m/s] on |doppler + r . v|
  double threshold_sigma = 3.0;    // the bound in units of the host's row scales, when given
  ScoreKind score = ScoreKind::count;
  double min_sample_determinant = 1e-3;  // |det| of the sample's direction matrix
  sdk::SamplingOptions sampling;

  bool operator==(const RansacOptions&) const = default;
};

// Throws std::invalid_argument naming the bad field by its config key.
void validate(const RansacOptions& options);

// Every key of the plugin: its field in RansacOptions (whose initializer is the default), type,
// range and help; read() ends with validate().
inline const sdk::OptionTable<RansacOptions> kRansacOptions{
    {
        sdk::option("inlier_threshold", &RansacOptions::inlier_threshold,
                    sdk::Range::greater_than(0.0), "Inlier bound on |doppler + r.v| [m/s], > 0."),
        sdk::option("threshold_sigma", &RansacOptions::threshold_sigma, sdk::Range::at_least(0.0),
                    "Inlier bound in units of the host's per-detection noise scales s_i, used "
                    "instead of inlier_threshold when the host gives scales ([noise]); 0: "
                    "ignore the scales, >= 0."),
        sdk::option("mode_merge_distance",
                    sdk::path(&RansacOptions::sampling, &sdk::SamplingOptions::modes,
                              &sdk::ModeOptions::merge_distance),
                    sdk::Range::greater_than(0.0),
                    "Several hypotheses: two closer than this [m/s] count as one mode, > 0."),
        sdk::option("mode_max_shared",
                    sdk::path(&RansacOptions::sampling, &sdk::SamplingOptions::modes,
                              &sdk::ModeOptions::max_shared),
                    {0.0, 1.0, true, false},
                    "Several hypotheses: a mode sharing this fraction of its inliers with a "
                    "better one is dropped, in (0, 1]."),
        sdk::option("success_probability",
                    sdk::path(&RansacOptions::sampling, &sdk::SamplingOptions::stopping,
                              &sdk::StoppingOptions::success_probability),
                    {0.0, 1.0, true, true},
                    "Probability of drawing at least one all-inlier sample, in (0, 1)."),
        sdk::option("outlier_ratio",
                    sdk::path(&RansacOptions::sampling, &sdk::SamplingOptions::stopping,
                              &sdk::StoppingOptions::outlier_ratio),
                    {0.0, 1.0, false, true},
                    "Assumed outlier ratio that fixes the sample count when adaptive = false, in "
                    "[0, 1)."),
        sdk::option("min_iterations",
                    sdk::path(&RansacOptions::sampling, &sdk::SamplingOptions::stopping,
                              &sdk::StoppingOptions::min_iterations),
                    sdk::Range::between(0, 1e6),
                    "Fewest minimal samples drawn, in [0, max_iterations]."),
        sdk::option("max_iterations",
                    sdk::path(&RansacOptions::sampling, &sdk::SamplingOptions::stopping,
                              &sdk::StoppingOptions::max_iterations),
                    sdk::Range::between(1, 1e6), "Most minimal samples drawn, in [1, 1000000]."),
        sdk::option("adaptive",
                    sdk::path(&RansacOptions::sampling, &sdk::SamplingOptions::stopping,
                              &sdk::StoppingOptions::adaptive),
                    "Update the needed sample count from the best support found so far."),
        sdk::option("local_optimization",
                    sdk::path(&RansacOptions::sampling, &sdk::SamplingOptions::local_optimization,
                              &sdk::LocalOptimizationOptions::enabled),
                    "LO-RANSAC: refit each new best on its inliers and rescore."),
        sdk::option("lo_iterations",
                    sdk::path(&RansacOptions::sampling, &sdk::SamplingOptions::local_optimization,
                              &sdk::LocalOptimizationOptions::iterations),
                    sdk::Range::between(1, 100),
                    "Refit-and-rescore rounds per new best when local_optimization is on, in "
                    "[1, 100]."),
        sdk::choice("score", &RansacOptions::score,
                    {{"count", ScoreKind::count}, {"msac", ScoreKind::msac}},
                    "Hypothesis score: \"count\" (RANSAC) or \"msac\" (truncated quadratic)."),
        sdk::option("min_sample_determinant", &RansacOptions::min_sample_determinant,
                    sdk::Range::at_least(0.0),
                    "Minimal samples whose direction matrix has a smaller |det| are skipped as "
                    "degenerate, >= 0."),
        sdk::option("prior_max_deviation",
                    sdk::path(&RansacOptions::sampling, &sdk::SamplingOptions::prior,
                              &sdk::PriorOptions::max_deviation),
                    sdk::Range::at_least(0.0),
                    "Prior rescue: largest distance [m/s] from the prior of a rescued hypothesis; "
                    "0 turns the rescue off."),
        sdk::option("prior_min_support",
                    sdk::path(&RansacOptions::sampling, &sdk::SamplingOptions::prior,
                              &sdk::PriorOptions::min_support),
                    sdk::Range::between(0.0, 1.0),
                    "Prior rescue: least support of the rescued hypothesis as a fraction of the "
                    "best one's, in [0, 1]."),
    },
    &validate};

class Ransac final : public sdk::OutlierRejector {
 public:
  static constexpr rave_capabilities capabilities =
      RAVE_CAPABILITY_LINEAR_MODEL | RAVE_CAPABILITY_ROW_SCALE | RAVE_CAPABILITY_HYPOTHESES;

  explicit Ransac(sdk::ConfigReader& config) : Ransac(kRansacOptions.read(config)) {}
  explicit Ransac(const RansacOptions& options);

  void reject(const sdk::RejectorCall& call, sdk::RejectorResult& result) override;

  const RansacOptions& options() const { return options_; }

 private:
  RansacOptions options_;
  sdk::DopplerProblem scaled_;  // the call's problem in units of its row scales (scratch)
};

}  // namespace rave::plugins::ransac
