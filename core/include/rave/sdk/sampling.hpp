// rave/sdk/sampling.hpp - the generic hypothesise-and-verify loop and its scoring policies.
//
// The split follows RansacLib (Sattler et al.) and PoseLib: a minimal solver is a free function
// (sdk::solve_minimal), a per-problem *estimator* adapts a problem to the loop, a *scoring
// policy* turns residuals into a score, and one sampling loop (`run_sampling`) does the rest:
//  - RANSAC: Fischler & Bolles, "Random sample consensus", CACM 24(6), 1981;
//  - the iteration count n = ceil(log(1 - p) / log(1 - w^s)) for success probability p, inlier
//    ratio w and sample size s (Hartley & Zisserman, "Multiple View Geometry", 2nd ed., eq. 4.18),
//    fixed from an assumed outlier ratio or updated from the best support so far (adaptive);
//  - MSAC and MLESAC scores: Torr & Zisserman, "MLESAC: A new robust estimator with application
//    to estimating image geometry", CVIU 78(1), 2000 (eq. 7 for MSAC, eqs. 15-18 for the
//    mixture likelihood and its EM estimate of the inlier fraction gamma);
//  - local optimisation: Chum, Matas, Kittler, "Locally optimized RANSAC", DAGM 2003 (here the
//    simple "inner" variant: refit on the inliers of each new best and rescore, a few times).
// Beyond the papers, the loop also tracks the best hypothesis near a prior (the last accepted
// velocity) so that a scan dominated by one moving object can be rescued (see PriorOptions).
//
// An estimator provides (see DopplerEstimator below for the one every rave rejector uses):
//   using Model = ...;
//   uint32_t sample_size() const;  // s
//   uint32_t num_data() const;     // N
//   std::optional<Model> minimal_solve(std::span<const uint32_t> sample) const;  // or nullopt
//   double residual(uint32_t i, const Model&) const;
//   std::optional<Model> refine(std::span<const uint32_t> inliers) const;  // non-minimal fit
//   double distance(const Model&, const Model&) const;  // for the prior gate
// and optionally, as fast loops (see DopplerProblem):
//   uint32_t count_within(const Model&, double threshold, uint32_t must_exceed) const;
//   std::vector<uint32_t> indices_within(const Model&, double threshold) const;
//   uint32_t mask_within(const Model&, double threshold, std::vector<uint8_t>& inside) const;
// A scoring policy provides
//   template <class E> Score operator()(const E&, const typename E::Model&
//                                       [, double cost_to_beat]) const;
//   double reported(const Score&) const;           // the number put in stats.score
// The optional cost_to_beat lets a policy stop early: once the hypothesis provably cannot reach
// a cost below it, the policy may return any Score with cost >= cost_to_beat (the loop then
// drops it). This is the early termination of verification in RansacLib and PoseLib: the
// results are those of full scoring, only faster.
//
// Randomness comes only from the seed passed to run_sampling (sdk::SplitMix64): the same seed
// gives the same samples, hence the same bits, on every platform.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "rave/plugin.h"
#include "rave/sdk/doppler.hpp"
#include "rave/sdk/plugin.hpp"
#include "rave/sdk/random.hpp"

namespace rave::sdk {

// ---------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------

struct StoppingOptions {
  double success_probability = 0.99999;  // p: chance that at least one sample is all inliers
  double outlier_ratio = 0.5;            // assumed e; sets the count when `adaptive` is false
  uint32_t min_iterations = 0;
  uint32_t max_iterations = 1000;
  // true: the needed count is recomputed from the best support so far (w = support / N), so a
  // clean scan stops early and a dirty one runs longer; false: exactly
  // clamp(n(1 - outlier_ratio), min_iterations, max_iterations) samples are drawn.
  bool adaptive = true;

  bool operator==(const StoppingOptions&) const = default;
};

struct LocalOptimizationOptions {
  bool enabled = false;
  uint32_t iterations = 5;  // refit-and-rescore rounds per new best hypothesis

  bool operator==(const LocalOptimizationOptions&) const = default;
};

// The prior rescue. When the best-supported hypothesis is farther than `max_deviation` from the
// prior, the loop returns the best hypothesis within `max_deviation` of the prior instead, if
// its support is at least `min_support` times the best's. Why: a radar looking sideways from a
// car often sees a truck fill most of the scan; the truck's velocity then has the majority and
// plain consensus follows it, while the last accepted estimate still points at the truth.
// max_deviation == 0 turns the rescue off (and the prior is then not even evaluated, so results
// are exactly those of the plain estimator).
struct PriorOptions {
  double max_deviation = 0.0;  // [m/s], 0 = off
  double min_support = 0.5;    // fraction of the best hypothesis' support

  bool enabled() const { return max_deviation > 0.0; }
  bool operator==(const PriorOptions&) const = default;
};

// Several modes (ABI 1.1 hypotheses). With count > 1 the loop also keeps a pool of the best
// distinct hypotheses (4 x count; two closer than `merge_distance` [m/s] count as one, the better
// kept) and returns up to `count` modes: the chosen hypothesis first, then the pool's best, each
// refit on its inliers like the chosen one, a mode kept only when it shares less than
// `max_shared` of its inliers with every better mode (non-maximum suppression on inlier sets).
// Given a prior (the motion model's prediction), the best hypothesis within `merge_distance` of
// it is kept apart from the pool and returned in the last place when no other mode lies near
// the prediction (distinct_modes): when a mover fills the scan, its many slightly different
// hypotheses would otherwise fill the pool and push out the static scene at the prediction,
// the one mode the temporal choice needs to see.
// count <= 1: exactly the single-mode loop (no pool, nothing else changes).
struct ModeOptions {
  uint32_t count = 1;
  double merge_distance = 0.15;  // [m/s]
  double max_shared = 0.5;

  bool operator==(const ModeOptions&) const = default;
};

struct SamplingOptions {
  StoppingOptions stopping;
  LocalOptimizationOptions local_optimization;
  PriorOptions prior;
  ModeOptions modes;

  bool operator==(const SamplingOptions&) const = default;
};

// The one check of a PriorOptions (every rejector with a prior rescue shares it); throws
// std::invalid_argument naming the bad field by its config key.
inline void validate(const PriorOptions& prior) {
  auto fail = [](const std::string& key, const std::string& what, double found) {
    throw std::invalid_argument("key '" + key + "': expected " + what + ", found " +
                                std::to_string(found));
  };
  if (!(prior.max_deviation >= 0.0) || std::isinf(prior.max_deviation)) {
    fail("prior_max_deviation", "a finite value >= 0 (0 = off)", prior.max_deviation);
  }
  if (!(prior.min_support >= 0.0 && prior.min_support <= 1.0)) {
    fail("prior_min_support", "a value >= 0 and <= 1", prior.min_support);
  }
}

// The one check of a SamplingOptions; throws std::invalid_argument naming the bad field by its
// config key, so that a plugin can pass the message straight on.
inline void validate(const SamplingOptions& o) {
  auto fail = [](const std::string& key, const std::string& what, double found) {
    throw std::invalid_argument("key '" + key + "': expected " + what + ", found " +
                                std::to_string(found));
  };
  const StoppingOptions& s = o.stopping;
  if (!(s.success_probability > 0.0 && s.success_probability < 1.0)) {
    fail("success_probability", "a value > 0 and < 1", s.success_probability);
  }
  if (!(s.outlier_ratio >= 0.0 && s.outlier_ratio < 1.0)) {
    fail("outlier_ratio", "a value >= 0 and < 1", s.outlier_ratio);
  }
  if (s.max_iterations < 1) fail("max_iterations", "at least 1", s.max_iterations);
  if (s.min_iterations > s.max_iterations) {
    fail("min_iterations", "at most max_iterations (" + std::to_string(s.max_iterations) + ")",
         s.min_iterations);
  }
  if (o.local_optimization.iterations < 1) {
    fail("lo_iterations", "at least 1", o.local_optimization.iterations);
  }
  validate(o.prior);
}

// n = ceil(log(1 - p) / log(1 - w^s)) (Hartley & Zisserman eq. 4.18), as a double so that the
// caller can clamp it; +infinity when w = 0 (no sample can be clean), 1 when w = 1.
inline double required_iterations(double inlier_ratio, uint32_t sample_size,
                                  double success_probability) {
  if (!(inlier_ratio > 0.0)) return std::numeric_limits<double>::infinity();
  if (inlier_ratio >= 1.0) return 1.0;
  const double clean = std::pow(inlier_ratio, static_cast<double>(sample_size));
  const double log_miss = std::log1p(-clean);
  if (!(log_miss < 0.0)) return std::numeric_limits<double>::infinity();
  return std::max(1.0, std::ceil(std::log(1.0 - success_probability) / log_miss));
}

// ---------------------------------------------------------------------------------------------
// Scores and scoring policies
// ---------------------------------------------------------------------------------------------

struct Score {
  double cost = std::numeric_limits<double>::infinity();  // the policy's objective, lower wins
  uint32_t support = 0;           // inliers of the hypothesis (drives adaptive stopping)
  double inlier_threshold = 0.0;  // |residual| < this is an inlier of the hypothesis
};

// Plain RANSAC consensus (Fischler & Bolles 1981): cost = -(number of |e| < threshold); ties
// are broken by nothing, so the first hypothesis with the largest support stays.
struct InlierCountScore {
  double threshold = 0.15;

  template <class E>
  Score operator()(const E& estimator, const typename E::Model& model,
                   double cost_to_beat = std::numeric_limits<double>::infinity()) const {
    uint32_t support = 0;
    if constexpr (requires { estimator.count_within(model, threshold, 0u); }) {
      // The estimator's vectorised loop; it may stop once the support cannot exceed the support
      // to beat (-cost_to_beat), returning a count that is not above it.
      const uint32_t must_exceed = cost_to_beat < 0.0 ? static_cast<uint32_t>(-cost_to_beat) : 0u;
      support = estimator.count_within(model, threshold, must_exceed);
    } else {
      const uint32_t n = estimator.num_data();
      for (uint32_t i = 0; i < n; ++i)
        support += std::abs(estimator.residual(i, model)) < threshold;
    }
    return {-static_cast<double>(support), support, threshold};
  }
  // stats.score: the inlier count.
  double reported(const Score& s) const { return s.support; }
};

// MSAC (Torr & Zisserman 2000, eq. 7): cost = sum_i min(e_i^2, t^2), a truncated quadratic, so
// that among hypotheses with similar support the one that fits its inliers better wins.
struct MsacScore {
  double threshold = 0.15;

  template <class E>
  Score operator()(const E& estimator, const typename E::Model& model,
                   double cost_to_beat = std::numeric_limits<double>::infinity()) const {
    const double t2 = threshold * threshold;
    double cost = 0.0;
    uint32_t support = 0;
    const uint32_t n = estimator.num_data();
    for (uint32_t i = 0; i < n; ++i) {
      const double e = estimator.residual(i, model);
      const double e2 = e * e;
      if (e2 < t2) {
        cost += e2;
        ++support;
      } else {
        cost += t2;
      }
      // Every term is >= 0: once the partial sum reaches cost_to_beat the hypothesis has lost.
      if (i % 64 == 63 && cost >= cost_to_beat) break;
    }
    return {cost, support, threshold};
  }
  // stats.score: the MSAC cost [m^2/s^2].
  double reported(const Score& s) const { return s.cost; }
};

// MLESAC (Torr & Zisserman 2000, eqs. 15-18): residuals are a mixture of inlier Gaussian noise
// N(0, sigma^2) and outliers uniform over a span w,
//     cost = -sum_i log(gamma N(e_i; 0, sigma^2) + (1 - gamma) / w),
// with the inlier fraction gamma estimated per hypothesis by `em_iterations` EM steps from 0.5.
// Inliers are the detections whose posterior inlier probability exceeds 0.5, i.e.
//     gamma N(e) > (1 - gamma) / w  <=>  e^2 < 2 sigma^2 log(gamma w / ((1 - gamma) sigma sqrt(2
//     pi)))
// so the inlier threshold adapts to the hypothesis (reported in Score::inlier_threshold).
struct MlesacScore {
  double sigma = 0.075;
  double span = 1.0;  // w, > 0: the range over which outlier residuals are spread
  uint32_t em_iterations = 5;

  // No cost_to_beat: the EM estimate of gamma needs every residual before any cost is known.
  template <class E>
  Score operator()(const E& estimator, const typename E::Model& model) const {
    const uint32_t n = estimator.num_data();
    const double peak = 1.0 / (sigma * std::sqrt(2.0 * std::numbers::pi));
    const double uniform = 1.0 / span;
    std::vector<double> density(n);
    for (uint32_t i = 0; i < n; ++i) {
      const double e = estimator.residual(i, model) / sigma;
      density[i] = peak * std::exp(-0.5 * e * e);
    }
    // gamma is kept off 0 and 1 so that both mixture terms stay alive and the logs finite.
    constexpr double kEdge = 1e-9;
    double gamma = 0.5;
    for (uint32_t k = 0; k < em_iterations; ++k) {
      double posterior_sum = 0.0;
      for (uint32_t i = 0; i < n; ++i) {
        const double in = gamma * density[i];
        posterior_sum += in / (in + (1.0 - gamma) * uniform);
      }
      gamma = std::clamp(posterior_sum / n, kEdge, 1.0 - kEdge);
    }
    double cost = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
      cost -= std::log(gamma * density[i] + (1.0 - gamma) * uniform);
    }
    const double ratio = gamma * peak / ((1.0 - gamma) * uniform);
    const double threshold = ratio > 1.0 ? sigma * std::sqrt(2.0 * std::log(ratio)) : 0.0;
    uint32_t support = 0;
    for (uint32_t i = 0; i < n; ++i) {
      support += std::abs(estimator.residual(i, model)) < threshold;
    }
    return {cost, support, threshold};
  }
  // stats.score: the negative log-likelihood of the mixture.
  double reported(const Score& s) const { return s.cost; }
};

// ---------------------------------------------------------------------------------------------
// The Doppler estimator: adapts a DopplerProblem to the loop
// ---------------------------------------------------------------------------------------------

class DopplerEstimator {
 public:
  using Model = Eigen::Vector3d;

  // min_abs_determinant: minimal samples whose directions span less (|det| of the 2x2 or 3x3
  // direction matrix) are degenerate: near-collinear in 2-D, near-coplanar in 3-D.
  DopplerEstimator(const DopplerProblem& problem, double min_abs_determinant)
      : problem_(problem), geometry_(problem), min_abs_determinant_(min_abs_determinant) {}
  // In units of per-detection noise scales: `scaled` is scaled_problem(geometry, s), so every
  // residual is e_i / s_i, refits are weighted by 1 / s_i^2 and covariances need no residual
  // variance; minimal samples are still solved and tested for degeneracy on `geometry`.
  DopplerEstimator(const DopplerProblem& scaled, const DopplerProblem& geometry,
                   double min_abs_determinant)
      : problem_(scaled),
        geometry_(geometry),
        min_abs_determinant_(min_abs_determinant),
        in_sigma_units_(true) {}

  uint32_t sample_size() const { return static_cast<uint32_t>(problem_.dimensions); }
  uint32_t num_data() const { return static_cast<uint32_t>(problem_.size()); }
  bool in_sigma_units() const { return in_sigma_units_; }

  std::optional<Model> minimal_solve(std::span<const uint32_t> sample) const {
    return solve_minimal(geometry_, sample, min_abs_determinant_);
  }

  double residual(uint32_t i, const Model& v) const { return problem_.residual(i, v); }
  uint32_t count_within(const Model& v, double threshold, uint32_t must_exceed) const {
    return problem_.count_within(v, threshold, must_exceed);
  }
  std::vector<uint32_t> indices_within(const Model& v, double threshold) const {
    return problem_.indices_within(v, threshold);
  }
  uint32_t mask_within(const Model& v, double threshold, std::vector<uint8_t>& inside) const {
    return problem_.mask_within(v, threshold, inside);
  }

  std::optional<Model> refine(std::span<const uint32_t> inliers) const {
    NormalEquations ne;
    for (uint32_t i : inliers) ne.add(problem_, i);
    return solve_normal_equations(ne, problem_.dimensions);
  }

  // Of the LS fit `v` on `inliers`: (H~^T H~)^-1 in sigma units (the scales are the noise), else
  // the residual variance times (H^T H)^-1. NaN when there is no redundancy.
  Eigen::Matrix3d covariance(std::span<const uint32_t> inliers, const Model& v) const {
    NormalEquations ne;
    double square_sum = 0.0;
    for (uint32_t i : inliers) {
      ne.add(problem_, i);
      const double e = problem_.residual(i, v);
      square_sum += e * e;
    }
    if (inliers.size() <= static_cast<std::size_t>(problem_.dimensions)) {
      return Eigen::Matrix3d::Constant(NAN);
    }
    if (in_sigma_units_) return observable_inverse(ne.hth, problem_.dimensions);
    return least_squares_covariance(ne, problem_.dimensions, square_sum);
  }

  // Over the observable components only.
  double distance(const Model& a, const Model& b) const {
    return velocity_distance(a, b, problem_.dimensions);
  }

 private:
  const DopplerProblem& problem_;
  const DopplerProblem& geometry_;
  double min_abs_determinant_;
  bool in_sigma_units_ = false;
};

// The problem in units of the noise scales: row i divided by s_i (> 0), so that its residual
// under v is (doppler_i + r_i . v) / s_i.
inline void scale_problem(const DopplerProblem& p, std::span<const double> scale,
                          DopplerProblem& out) {
  out.dimensions = p.dimensions;
  out.snr = p.snr;
  const std::size_t n = p.size();
  out.rx.resize(n);
  out.ry.resize(n);
  out.rz.resize(n);
  out.doppler.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double inverse = 1.0 / scale[i];
    out.rx[i] = p.rx[i] * inverse;
    out.ry[i] = p.ry[i] * inverse;
    out.rz[i] = p.rz[i] * inverse;
    out.doppler[i] = p.doppler[i] * inverse;
  }
}

// The linear-model estimator (ABI 1.1): the same loop over a model's rows, n unknowns, minimal
// samples of n rows (see solve_minimal_model for the determinant test), LS refits by the n x n
// normal equations. For a single radar's model (a_i = r_i) it draws the same samples and keeps
// the same inliers as DopplerEstimator, so the answers agree to rounding.
class ModelEstimator {
 public:
  using Model = Solution;

  ModelEstimator(const DopplerProblem& problem, double min_abs_determinant)
      : problem_(problem), min_abs_determinant_(min_abs_determinant) {}

  uint32_t sample_size() const { return static_cast<uint32_t>(problem_.unknowns); }
  uint32_t num_data() const { return static_cast<uint32_t>(problem_.size()); }

  std::optional<Model> minimal_solve(std::span<const uint32_t> sample) const {
    return solve_minimal_model(problem_, sample, min_abs_determinant_);
  }

  double residual(uint32_t i, const Model& x) const { return problem_.residual(i, x); }

  std::optional<Model> refine(std::span<const uint32_t> inliers) const {
    ModelNormalEquations ne(problem_.unknowns);
    for (uint32_t i : inliers) ne.add(problem_, i);
    return solve_normal_equations(ne);
  }

  double distance(const Model& a, const Model& b) const { return solution_distance(a, b); }

 private:
  const DopplerProblem& problem_;
  double min_abs_determinant_;
};

// Calls f(estimator, prior) with the estimator of the call's problem: DopplerEstimator and the
// prior velocity, or with a linear model ModelEstimator and the prior's n values. A sampling
// rejector written once as a generic lambda serves both.
template <class F>
void with_estimator(const RejectorCall& call, double min_abs_determinant, F&& f) {
  if (call.has_model()) {
    f(ModelEstimator(call.problem, min_abs_determinant), call.prior_solution);
  } else {
    f(DopplerEstimator(call.problem, min_abs_determinant), call.prior);
  }
}

// ---------------------------------------------------------------------------------------------
// The loop
// ---------------------------------------------------------------------------------------------

struct SamplingStats {
  uint32_t iterations = 0;           // minimal samples drawn (degenerate ones included)
  uint32_t degenerate_samples = 0;   // samples the minimal solver refused
  uint32_t local_optimizations = 0;  // refits accepted by local optimisation
  rave_termination termination = RAVE_TERMINATION_UNKNOWN;
  bool prior_used = false;  // the result is the prior-near hypothesis, not the best-supported
  Score best_score;         // of the best-supported hypothesis (before the final refit)
};

template <class Model>
struct SampledMode {
  Model model;
  Score score;
  std::vector<uint32_t> inliers;  // ascending
};

template <class Model>
struct SamplingResult {
  std::optional<Model> model;     // nullopt: no non-degenerate sample was found
  Score score;                    // of `model`
  std::vector<uint32_t> inliers;  // of `model`, ascending
  SamplingStats stats;
  // With ModeOptions::count > 1: the distinct modes, the first one `model` itself.
  std::vector<SampledMode<Model>> modes;
};

namespace detail {

template <class E>
std::vector<uint32_t> inliers_of(const E& estimator, const typename E::Model& model,
                                 double threshold) {
  if constexpr (requires { estimator.indices_within(model, threshold); }) {
    return estimator.indices_within(model, threshold);  // a vectorised loop, same indices
  }
  // Branch-free compaction: every index is written, the end advances only past inliers. The
  // inlier pattern of a scan is random, so a branch here mispredicts about once per outlier.
  const uint32_t n = estimator.num_data();
  std::vector<uint32_t> out(n);
  uint32_t kept = 0;
  for (uint32_t i = 0; i < n; ++i) {
    out[kept] = i;
    kept += std::abs(estimator.residual(i, model)) < threshold ? 1u : 0u;
  }
  out.resize(kept);
  return out;
}

// The same test as a mask (resized to the data, 1 for an inlier), returning the inlier count:
// the estimator's vectorised loop when it has one.
template <class E>
uint32_t inlier_flags(const E& estimator, const typename E::Model& model, double threshold,
                      std::vector<uint8_t>& inside) {
  if constexpr (requires { estimator.mask_within(model, threshold, inside); }) {
    return estimator.mask_within(model, threshold, inside);
  }
  const uint32_t n = estimator.num_data();
  inside.resize(n);
  uint32_t count = 0;
  for (uint32_t i = 0; i < n; ++i) {
    inside[i] = std::abs(estimator.residual(i, model)) < threshold ? 1 : 0;
    count += inside[i];
  }
  return count;
}

template <class Model>
struct Candidate {
  std::optional<Model> model;
  Score score;
};

// Refits a hypothesis on its inliers until its inlier set stops changing (at most kRefits
// times), so that the model is the LS solution of exactly the inliers it reports: a single
// refit of a noisy minimal hypothesis can still hold a stray detection or miss a good one.
// When a refit fails (too few or degenerate inliers) the last good model stays.
template <class E, class Scorer>
SampledMode<typename E::Model> settle(const E& estimator, const Scorer& scorer,
                                      const Candidate<typename E::Model>& start) {
  constexpr int kRefits = 5;
  const uint32_t s = estimator.sample_size();
  SampledMode<typename E::Model> mode{*start.model, start.score, {}};
  mode.inliers = inliers_of(estimator, mode.model, mode.score.inlier_threshold);
  for (int k = 0; k < kRefits && mode.inliers.size() >= s; ++k) {
    const auto refit = estimator.refine(mode.inliers);
    if (!refit) break;
    const Score refit_score = scorer(estimator, *refit);
    std::vector<uint32_t> refit_inliers =
        inliers_of(estimator, *refit, refit_score.inlier_threshold);
    const bool settled = refit_inliers == mode.inliers;
    mode.model = *refit;
    mode.score = refit_score;
    mode.inliers = std::move(refit_inliers);
    if (settled) break;
  }
  return mode;
}

// The distinct hypotheses seen so far, at most `capacity`: one closer than `merge_distance` to
// a pooled one replaces it when better, else it takes the place of the worst when better.
template <class E>
class ModePool {
 public:
  using Model = typename E::Model;
  ModePool(const E& estimator, const ModeOptions& options)
      : estimator_(estimator), options_(options), capacity_(4 * options.count) {}

  bool active() const { return options_.count > 1; }
  // The prediction's own mode: from now on, the best hypothesis offered within merge_distance
  // of `prior` (kept outside the pool, so that no better mode can push it out). The prior
  // itself is offered first (run_sampling), so it starts the anchored mode.
  void anchor(const Model& prior) {
    if (active()) anchor_prior_ = prior;
  }
  // The anchored mode; none without a prior or before anything near it was offered.
  const Candidate<Model>* anchored() const { return anchor_.model ? &anchor_ : nullptr; }
  const std::optional<Model>& prior() const { return anchor_prior_; }
  // A hypothesis costing this much or more changes nothing in the pool (-inf when inactive:
  // the pool then asks for no score at all).
  double cost_to_enter() const {
    if (!active()) return -std::numeric_limits<double>::infinity();
    if (pool_.size() < capacity_) return std::numeric_limits<double>::infinity();
    return worst()->score.cost;
  }
  void offer(const Model& model, const Score& score) {
    if (!active()) return;
    if (anchor_prior_ && score.cost < anchor_.score.cost &&
        estimator_.distance(*anchor_prior_, model) < options_.merge_distance) {
      anchor_ = {model, score};
    }
    for (Candidate<Model>& c : pool_) {
      if (estimator_.distance(*c.model, model) < options_.merge_distance) {
        if (score.cost < c.score.cost) c = {model, score};
        return;
      }
    }
    if (pool_.size() < capacity_) {
      pool_.push_back({model, score});
    } else if (score.cost < worst()->score.cost) {
      *worst() = {model, score};
    }
  }
  // Best first.
  std::vector<Candidate<Model>> sorted() const {
    std::vector<Candidate<Model>> out = pool_;
    std::stable_sort(out.begin(), out.end(),
                     [](const auto& a, const auto& b) { return a.score.cost < b.score.cost; });
    return out;
  }

 private:
  auto worst() const {
    return std::max_element(pool_.begin(), pool_.end(), [](const auto& a, const auto& b) {
      return a.score.cost < b.score.cost;
    });
  }
  auto worst() {
    return std::max_element(pool_.begin(), pool_.end(), [](const auto& a, const auto& b) {
      return a.score.cost < b.score.cost;
    });
  }

  const E& estimator_;
  ModeOptions options_;
  std::size_t capacity_;
  std::vector<Candidate<Model>> pool_;
  std::optional<Model> anchor_prior_;
  Candidate<Model> anchor_;  // no model until one near the prior is offered
};

// Detection i is an inlier (1) or not (0): a kept mode's inliers as distinct_modes compares
// every pool candidate with them.
inline std::vector<uint8_t> inlier_mask(const std::vector<uint32_t>& inliers, uint32_t n) {
  std::vector<uint8_t> mask(n, 0);
  for (const uint32_t i : inliers) mask[i] = 1;
  return mask;
}

// The fraction of `a`'s inliers (indices) that are inliers of `mask`. A lookup per index, not a
// merge of two sorted lists, whose branches mispredicted as randomly as the inlier patterns.
inline double shared_fraction(const std::vector<uint32_t>& a, const std::vector<uint8_t>& mask) {
  if (a.empty()) return 1.0;
  std::size_t shared = 0;
  for (const uint32_t i : a) shared += mask[i];
  return static_cast<double>(shared) / static_cast<double>(a.size());
}

// The same for a set given as a mask with `count` ones, 8 flags at a time: the bytes of
// (a & mask) are 0 or 1, so multiplying their word by 0x0101...01 sums them into the top byte.
inline double shared_fraction(const std::vector<uint8_t>& a, uint32_t count,
                              const std::vector<uint8_t>& mask) {
  if (count == 0) return 1.0;
  const std::size_t n = a.size();
  std::size_t shared = 0, i = 0;
  for (; i + 8 <= n; i += 8) {
    uint64_t wa, wm;
    std::memcpy(&wa, a.data() + i, 8);
    std::memcpy(&wm, mask.data() + i, 8);
    shared += ((wa & wm) * 0x0101010101010101ull) >> 56;
  }
  for (; i < n; ++i) shared += a[i] & mask[i];
  return static_cast<double>(shared) / static_cast<double>(count);
}

// The chi-square of a velocity difference `d` under covariance `sum` on the observable axes
// (+inf when `sum` is not positive definite there).
inline double difference_chi2(const Eigen::Vector3d& d, const Eigen::Matrix3d& sum, int dims) {
  // In fixed-capacity storage: the dynamic-size factorisation without a heap allocation.
  const Eigen::LDLT<SolutionMatrix> ldlt(sum.topLeftCorner(dims, dims));
  if (!sum.topLeftCorner(dims, dims).allFinite() || ldlt.info() != Eigen::Success ||
      !(ldlt.vectorD().minCoeff() > 0.0)) {
    return std::numeric_limits<double>::infinity();
  }
  return d.head(dims).dot(ldlt.solve(d.head(dims)));
}

// The 99.9 % chi-square quantile for 2 or 3 degrees of freedom: two velocities this far apart
// under their noise are different velocities.
inline double distinct_chi2(int dims) { return dims == 2 ? 13.82 : 16.27; }

// Whether two settled modes' velocities differ beyond their noise (estimators with a
// covariance; never for the others).
template <class E>
bool significantly_apart(const E& estimator, const SampledMode<typename E::Model>& a,
                         const SampledMode<typename E::Model>& b) {
  if constexpr (requires { estimator.covariance(a.inliers, a.model); }) {
    const double d2 = difference_chi2(
        a.model - b.model,
        estimator.covariance(a.inliers, a.model) + estimator.covariance(b.inliers, b.model),
        static_cast<int>(estimator.sample_size()));
    return std::isfinite(d2) && d2 > distinct_chi2(static_cast<int>(estimator.sample_size()));
  } else {
    return false;
  }
}

// A mode is near the prior (the motion model's prediction) within this many merge distances.
inline constexpr double kNearPriorMerges = 2.0;

// Whether the settled anchored mode is still the prediction's: near it (kNearPriorMerges, the
// nearness distinct_modes asks of the other modes) and not significantly off it under the
// mode's own covariance. A refit that slides further has taken in part of a mover sharing the
// band (hard_crowd_3d's captured scans: 0.1-0.2 m/s off with 60-125 inliers, which the
// chi-square test refuses), a worse answer than refusing the scan. A sparse side radar's static
// scene that a prediction lags behind while the car accelerates stays (radarscenes radar4 at
// 13 m/s: 4 statics of 6 detections 0.16 m/s from the prediction, which merge_distance alone
// refused; with 2 merge_distance radar4 loses 3 fewer scans and nuScenes 0103 right 1).
template <class E>
bool stays_at_prior(const E& estimator, const SampledMode<typename E::Model>& mode,
                    const typename E::Model& prior, double merge_distance) {
  if (!(estimator.distance(mode.model, prior) < kNearPriorMerges * merge_distance)) return false;
  if constexpr (requires { estimator.covariance(mode.inliers, mode.model); }) {
    const int dims = static_cast<int>(estimator.sample_size());
    return difference_chi2(mode.model - prior, estimator.covariance(mode.inliers, mode.model),
                           dims) <= distinct_chi2(dims);
  } else {
    return true;
  }
}

inline constexpr double kNearCopy = 0.8;

// The chosen mode first, then the pool's settled candidates, each kept when it shares less
// than max_shared of its inliers with every mode kept before it, up to options.count. When none
// of them lies within 2 merge_distance of the prior (the motion model's prediction), the
// prediction's anchored mode takes the last place: a mover that fills the scan offers many
// slightly different hypotheses that can push the static scene out of the pool, and the
// temporal choice must still see the prediction's support. It is kept even when it shares more,
// if its velocity differs significantly from every kept mode's (chi-square of the difference
// under the two covariances above 16): detections whose directions are blind to the difference
// between two velocities are inliers of both (a side radar's near-boresight ones when a mover
// differs from the static scene along the radar's y).
template <class E, class Scorer>
std::vector<SampledMode<typename E::Model>> distinct_modes(const E& estimator, const Scorer& scorer,
                                                           const ModePool<E>& pool,
                                                           SampledMode<typename E::Model> chosen,
                                                           const ModeOptions& options) {
  std::vector<SampledMode<typename E::Model>> modes;
  std::vector<std::vector<uint8_t>> masks;  // masks[k]: modes[k]'s inliers
  auto keep = [&](SampledMode<typename E::Model> mode) {
    masks.push_back(inlier_mask(mode.inliers, estimator.num_data()));
    modes.push_back(std::move(mode));
  };
  keep(std::move(chosen));
  auto keep_if_distinct = [&](SampledMode<typename E::Model> mode, bool anchored) {
    if (mode.inliers.size() <= estimator.sample_size()) return false;
    for (std::size_t k = 0; k < modes.size(); ++k) {
      if (!(shared_fraction(mode.inliers, masks[k]) < options.max_shared ||
            (anchored && significantly_apart(estimator, mode, modes[k])))) {
        return false;
      }
    }
    keep(std::move(mode));
    return true;
  };
  auto near_prior = [&] {
    return std::any_of(modes.begin(), modes.end(), [&](const auto& kept) {
      return estimator.distance(kept.model, *pool.prior()) <
             kNearPriorMerges * options.merge_distance;
    });
  };
  // A pool candidate whose own inliers are nearly all a kept mode's (kNearCopy) is not refit at
  // all: most of the pool is such near-copies of the best mode, and their refits were most of
  // the modes' cost (default.toml 84-99 -> 61-69 us per 300-detection scan). Only near-copies:
  // a candidate sharing merely max_shared before its refit can still settle onto a mode of its
  // own (one scan of hard_automotive_2d).
  const double near_copy = std::max(kNearCopy, options.max_shared);
  std::vector<uint8_t> raw_mask;
  auto offer_candidate = [&](const Candidate<typename E::Model>& candidate) {
    const uint32_t raw =
        inlier_flags(estimator, *candidate.model, candidate.score.inlier_threshold, raw_mask);
    const bool overlaps = std::any_of(masks.begin(), masks.end(), [&](const auto& mask) {
      return shared_fraction(raw_mask, raw, mask) >= near_copy;
    });
    if (!overlaps) keep_if_distinct(settle(estimator, scorer, candidate), false);
  };
  const std::vector<Candidate<typename E::Model>> candidates = pool.sorted();
  auto next = candidates.begin();
  const std::size_t pool_places = pool.anchored() ? options.count - 1 : options.count;
  for (; next != candidates.end() && modes.size() < pool_places; ++next) offer_candidate(*next);
  if (pool.anchored() && !near_prior()) {
    SampledMode<typename E::Model> anchored = settle(estimator, scorer, *pool.anchored());
    if (stays_at_prior(estimator, anchored, *pool.prior(), options.merge_distance)) {
      keep_if_distinct(std::move(anchored), true);
    }
  }
  for (; next != candidates.end() && modes.size() < options.count; ++next) offer_candidate(*next);
  return modes;
}

// A hypothesis' score; a scorer that can stop early is told the cost it has to beat (the
// parameter is optional for a policy).
template <class E, class Scorer>
Score score_within(const E& estimator, const Scorer& scorer, const typename E::Model& model,
                   double cost_to_beat) {
  if constexpr (requires { scorer(estimator, model, cost_to_beat); }) {
    return scorer(estimator, model, cost_to_beat);
  } else {
    return scorer(estimator, model);
  }
}

// How many samples the stopping rule asks for: fixed from the assumed outlier ratio, or
// (adaptive) from the best support found so far; `required` is the rule's own count, `needed`
// that count clamped to [min_iterations, max_iterations].
struct IterationBudget {
  IterationBudget(const StoppingOptions& stop, uint32_t num_data, uint32_t sample_size)
      : stop_(stop), n_(num_data), s_(sample_size) {
    if (!stop.adaptive) {
      set(required_iterations(1.0 - stop.outlier_ratio, s_, stop.success_probability));
    }
  }
  // The best hypothesis changed (or, before the loop, whether there is one yet).
  void update(bool have_best, uint32_t best_support) {
    if (!stop_.adaptive) return;
    set(have_best ? required_iterations(static_cast<double>(best_support) / n_, s_,
                                        stop_.success_probability)
                  : std::numeric_limits<double>::infinity());
  }
  double required = 0.0;
  uint32_t needed = 0;

 private:
  void set(double r) {
    required = r;
    needed = static_cast<uint32_t>(std::clamp(r, static_cast<double>(stop_.min_iterations),
                                              static_cast<double>(stop_.max_iterations)));
  }
  const StoppingOptions& stop_;
  uint32_t n_, s_;
};

// Local optimisation of a new best: refit on its inliers while that lowers the cost and the
// refit stays `acceptable`.
template <class E, class Scorer, class Acceptable>
void optimise_locally(const E& estimator, const Scorer& scorer,
                      const LocalOptimizationOptions& options, Candidate<typename E::Model>& c,
                      SamplingStats& stats, const Acceptable& acceptable) {
  if (!options.enabled) return;
  for (uint32_t k = 0; k < options.iterations; ++k) {
    const auto inliers = inliers_of(estimator, *c.model, c.score.inlier_threshold);
    if (inliers.size() < estimator.sample_size()) return;
    std::optional<typename E::Model> refit = estimator.refine(inliers);
    if (!refit || !acceptable(*refit)) return;
    const Score refit_score = scorer(estimator, *refit);
    if (!(refit_score.cost < c.score.cost)) return;
    c = {refit, refit_score};
    ++stats.local_optimizations;
  }
}

// The chosen candidate refit until its inlier set is stable, and the distinct modes beside it.
template <class E, class Scorer>
void settle_result(const E& estimator, const Scorer& scorer,
                   const Candidate<typename E::Model>& chosen, ModePool<E>& pool,
                   const ModeOptions& modes, SamplingResult<typename E::Model>& result) {
  SampledMode<typename E::Model> settled = settle(estimator, scorer, chosen);
  result.model = settled.model;
  result.score = settled.score;
  result.inliers = settled.inliers;
  if (pool.active()) {
    result.modes = distinct_modes(estimator, scorer, pool, std::move(settled), modes);
  }
}

// The prior rescue's test, once the best hypothesis is far from the prior: the best one near it
// replaces it when it has at least min_support x its support.
template <class Model>
bool rescues(const Candidate<Model>& near_prior, const Candidate<Model>& best,
             const PriorOptions& prior) {
  return near_prior.model && near_prior.score.support >= prior.min_support * best.score.support;
}

}  // namespace detail

// Draws minimal samples, scores each hypothesis with `scorer`, keeps the best (lowest cost; the
// first one on ties), optionally locally optimises each new best, stops by the rule in
// StoppingOptions, applies the prior rescue, and finally refits on the chosen hypothesis'
// inliers (`estimator.refine`, repeated until the inlier set is stable), returning that refit
// and its own inliers. When the refit fails (too few or degenerate inliers) the last good model
// is returned.
template <class E, class Scorer>
SamplingResult<typename E::Model> run_sampling(const E& estimator, const Scorer& scorer,
                                               const SamplingOptions& options, uint64_t seed,
                                               const std::optional<typename E::Model>& prior = {}) {
  using Model = typename E::Model;
  SamplingResult<Model> result;
  SamplingStats& stats = result.stats;
  const uint32_t n = estimator.num_data();
  const uint32_t s = estimator.sample_size();
  if (n < s) return result;

  const bool use_prior = options.prior.enabled() && prior.has_value();
  detail::Candidate<Model> best, near_prior;
  auto is_near_prior = [&](const Model& m) {
    return use_prior && estimator.distance(m, *prior) <= options.prior.max_deviation;
  };

  // Local optimisation of a new best (near the prior: a refit must stay near it).
  auto optimise = [&](detail::Candidate<Model>& c, bool keep_near_prior) {
    detail::optimise_locally(estimator, scorer, options.local_optimization, c, stats,
                             [&](const Model& m) { return !keep_near_prior || is_near_prior(m); });
  };

  // A hypothesis matters only if it beats the best, or, near the prior, the best near it: the
  // scorer may stop as soon as it cannot beat the weaker of those two.
  detail::ModePool<E> pool(estimator, options.modes);
  auto consider = [&](const Model& model) {
    const bool near = is_near_prior(model);
    const double cost_to_beat =
        std::max(near ? std::max(best.score.cost, near_prior.score.cost) : best.score.cost,
                 pool.cost_to_enter());
    const Score score = detail::score_within(estimator, scorer, model, cost_to_beat);
    if (score.cost < best.score.cost) {
      best = {model, score};
      optimise(best, false);
    }
    if (near && score.cost < near_prior.score.cost) {
      near_prior = {model, score};
      optimise(near_prior, true);
    }
    pool.offer(model, score);
  };

  // The prior competes as a hypothesis of its own, so that it can be returned even when no
  // sample happens to land near it; with several modes it also seeds one (a prediction of the
  // static scene that no sample may hit when a mover fills the scan).
  if (use_prior || (pool.active() && prior.has_value())) {
    pool.anchor(*prior);
    consider(*prior);  // the first hypothesis: nothing to beat yet, so it is scored in full
  }

  detail::IterationBudget budget(options.stopping, n, s);
  budget.update(best.model.has_value(), best.score.support);

  SplitMix64 rng(seed);
  std::vector<uint32_t> sample(s);
  while (stats.iterations < budget.needed) {
    ++stats.iterations;
    sample_distinct(rng, n, s, sample.data());
    const std::optional<Model> model = estimator.minimal_solve(sample);
    if (!model) {
      ++stats.degenerate_samples;
      continue;
    }
    const uint32_t support_before = best.score.support;
    consider(*model);
    if (best.score.support != support_before) budget.update(true, best.score.support);
  }
  stats.termination = stats.iterations >= budget.required ? RAVE_TERMINATION_CONFIDENCE_REACHED
                                                          : RAVE_TERMINATION_MAX_ITERATIONS;
  if (!best.model) return result;
  stats.best_score = best.score;

  stats.prior_used =
      use_prior && !is_near_prior(*best.model) && detail::rescues(near_prior, best, options.prior);
  detail::settle_result(estimator, scorer, stats.prior_used ? near_prior : best, pool,
                        options.modes, result);
  return result;
}

// ---------------------------------------------------------------------------------------------
// From the loop to a rejector plugin's result (shared by ransac, mlesac and the LMedS template)
// ---------------------------------------------------------------------------------------------

// Refuses a scan with fewer detections than one minimal sample (RAVE_STATUS_TOO_FEW_DETECTIONS).
inline void require_minimal_sample(std::string_view plugin, const RejectorCall& call) {
  require_detections(plugin, call, static_cast<std::size_t>(call.unknowns()), "minimal sample");
}

// Writes a finished run into `result`: velocity (or a linear model's solution), mask,
// statistics and the policy's reported score. A run without a model (every minimal sample
// degenerate) is RAVE_STATUS_DEGENERATE.
template <class Scorer, class Model>
void write_rejector_result(std::string_view plugin, const Scorer& scorer,
                           const SamplingResult<Model>& run, RejectorResult& result) {
  result.iterations = run.stats.iterations;
  result.degenerate_samples = run.stats.degenerate_samples;
  if (!run.model) {
    throw Error(RAVE_STATUS_DEGENERATE,
                std::string(plugin) + ": none of " + std::to_string(run.stats.iterations) +
                    " minimal samples spans the velocity space (all detections on one line of "
                    "sight or plane?)");
  }
  result.set_estimate(*run.model);
  for (uint32_t i : run.inliers) result.inlier_mask[i] = 1;
  result.termination = run.stats.termination;
  result.prior_used = run.stats.prior_used;
  result.score = scorer.reported(run.stats.best_score);
}

}  // namespace rave::sdk

namespace rave::sdk {

// How a rejector's modes get their consensus log-likelihood, -0.5 sum_i (min(z_i^2, T^2) +
// log s_i^2): the residuals in units of `unit` (1 when the estimator is in sigma units, e.g.
// a third of an absolute inlier threshold otherwise), truncated at T = `truncation` sigmas as
// in MSAC, plus each detection's log s_i^2 (`log_scale_sum`; constant within one call, it keeps
// calls with different scales comparable). Differences between modes are log-likelihood ratios.
struct ModeLikelihood {
  double unit = 1.0;
  double truncation = 3.0;
  double log_scale_sum = 0.0;
};

inline double mode_log_likelihood(const DopplerEstimator& estimator, const Eigen::Vector3d& v,
                                  const ModeLikelihood& likelihood) {
  const double t2 = likelihood.truncation * likelihood.truncation;
  const double inverse_unit = 1.0 / likelihood.unit;
  double cost = 0.0;
  for (uint32_t i = 0; i < estimator.num_data(); ++i) {
    const double z = estimator.residual(i, v) * inverse_unit;
    cost += std::min(z * z, t2);
  }
  return -0.5 * (cost + likelihood.log_scale_sum);
}

// sum_i log s_i^2 (0 without scales), as the log of products of 16 scales: one logarithm per
// 16 detections instead of one each (it was 3 % of the tracking pipeline's time). Only scales
// beyond 1e+-19 can take a product of 16 out of the normal range; such a block takes one
// logarithm per scale.
inline double log_scale_sum(std::span<const double> scale) {
  constexpr std::size_t kBlock = 16;
  double sum = 0.0;
  for (std::size_t begin = 0; begin < scale.size(); begin += kBlock) {
    const std::size_t end = std::min(scale.size(), begin + kBlock);
    double product = 1.0;
    for (std::size_t i = begin; i < end; ++i) product *= scale[i];
    if (std::isnormal(product)) {
      sum += 2.0 * std::log(product);
    } else {
      for (std::size_t i = begin; i < end; ++i) sum += 2.0 * std::log(scale[i]);
    }
  }
  return sum;
}

// One mode of velocity `v` as the ABI returns it: its covariance over `inliers`
// (DopplerEstimator::covariance), the inlier count and mask, the policy's reported score and the
// consensus log-likelihood (vz = 0 in 2-D).
inline HypothesisResult hypothesis_of(const DopplerEstimator& estimator, const Eigen::Vector3d& v,
                                      const std::vector<uint32_t>& inliers, double reported_score,
                                      const ModeLikelihood& likelihood) {
  HypothesisResult mode;
  Eigen::Vector3d velocity = v;
  if (estimator.sample_size() == 2) velocity.z() = 0.0;
  mode.solution = Solution(velocity);
  mode.covariance = SolutionMatrix(estimator.covariance(inliers, v));
  mode.inliers = static_cast<uint32_t>(inliers.size());
  mode.mask.assign(estimator.num_data(), uint8_t{0});
  for (uint32_t i : inliers) mode.mask[i] = 1;
  mode.score = reported_score;
  mode.log_likelihood = mode_log_likelihood(estimator, v, likelihood);
  return mode;
}

// The fraction of an inlier set (ascending indices) flagged in a mode's mask: a plugin that
// builds its own modes compares them with it as distinct_modes does.
using detail::shared_fraction;

// Writes a run's modes (ModeOptions::count > 1) into result.hypotheses (hypothesis_of each).
// Without modes in the run, the one result is the only mode.
template <class Scorer>
void write_rejector_modes(const DopplerEstimator& estimator, const Scorer& scorer,
                          const SamplingResult<Eigen::Vector3d>& run,
                          const ModeLikelihood& likelihood, RejectorResult& result) {
  result.hypotheses.clear();
  if (!run.model) return;
  if (run.modes.empty()) {
    result.hypotheses.push_back(
        hypothesis_of(estimator, *run.model, run.inliers, scorer.reported(run.score), likelihood));
    return;
  }
  for (const auto& m : run.modes) {
    result.hypotheses.push_back(
        hypothesis_of(estimator, m.model, m.inliers, scorer.reported(m.score), likelihood));
  }
}

}  // namespace rave::sdk
