// The generic sampling loop of rave/sdk/sampling.hpp with a mock estimator whose support is
// known exactly, so that iteration counts can be checked to the sample.
#include "rave/sdk/sampling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace {

using rave::sdk::SamplingOptions;

// Every non-degenerate hypothesis explains exactly the first `supported` of `n` data; every
// `degenerate_every`-th sample (0 = never) is refused by the minimal solver.
struct MockEstimator {
  using Model = double;
  uint32_t n = 300;
  uint32_t s = 3;
  uint32_t supported = 150;
  uint32_t degenerate_every = 0;
  mutable uint32_t minimal_calls = 0;
  mutable uint32_t refine_calls = 0;

  uint32_t sample_size() const { return s; }
  uint32_t num_data() const { return n; }
  std::optional<Model> minimal_solve(std::span<const uint32_t>) const {
    ++minimal_calls;
    if (degenerate_every != 0 && minimal_calls % degenerate_every == 0) return std::nullopt;
    return static_cast<double>(minimal_calls);
  }
  double residual(uint32_t i, const Model&) const { return i < supported ? 0.0 : 100.0; }
  std::optional<Model> refine(std::span<const uint32_t>) const {
    ++refine_calls;
    return 0.0;
  }
  double distance(const Model& a, const Model& b) const { return std::abs(a - b); }
};

SamplingOptions fixed_count() {
  SamplingOptions o;
  o.stopping.adaptive = false;
  return o;
}

TEST(RequiredIterations, MatchesTheClosedForm) {
  EXPECT_EQ(rave::sdk::required_iterations(0.5, 3, 0.99999), 87.0);
  EXPECT_EQ(rave::sdk::required_iterations(0.5, 2, 0.99999), 41.0);
  EXPECT_EQ(rave::sdk::required_iterations(0.7, 3, 0.99999), 28.0);
  EXPECT_EQ(rave::sdk::required_iterations(1.0, 3, 0.99999), 1.0);
  EXPECT_TRUE(std::isinf(rave::sdk::required_iterations(0.0, 3, 0.99999)));
}

TEST(SamplingLoop, FixedCountRunsExactly87SamplesForHalfOutliers) {
  MockEstimator est;
  est.supported = 290;  // a clean scan must not stop a fixed-count run early
  const auto r = rave::sdk::run_sampling(est, rave::sdk::InlierCountScore{0.15}, fixed_count(), 1);
  EXPECT_EQ(r.stats.iterations, 87u);
  EXPECT_EQ(est.minimal_calls, 87u);
  EXPECT_EQ(r.stats.termination, RAVE_TERMINATION_CONFIDENCE_REACHED);
  ASSERT_TRUE(r.model.has_value());
  EXPECT_EQ(r.inliers.size(), 290u);
}

TEST(SamplingLoop, FixedCountIsCappedByMaxIterations) {
  MockEstimator est;
  SamplingOptions o = fixed_count();
  o.stopping.max_iterations = 50;
  const auto r = rave::sdk::run_sampling(est, rave::sdk::InlierCountScore{0.15}, o, 1);
  EXPECT_EQ(r.stats.iterations, 50u);
  EXPECT_EQ(r.stats.termination, RAVE_TERMINATION_MAX_ITERATIONS);
}

TEST(SamplingLoop, AdaptiveStopsFromTheBestSupport) {
  MockEstimator est;
  est.supported = 210;  // w = 0.7 -> ceil(log(1e-5) / log(1 - 0.343)) = 28
  const auto r =
      rave::sdk::run_sampling(est, rave::sdk::InlierCountScore{0.15}, SamplingOptions{}, 1);
  EXPECT_EQ(r.stats.iterations, 28u);
  EXPECT_EQ(r.stats.termination, RAVE_TERMINATION_CONFIDENCE_REACHED);
  EXPECT_EQ(r.stats.best_score.support, 210u);
}

TEST(SamplingLoop, AdaptiveRespectsMinIterations) {
  MockEstimator est;
  est.supported = 210;
  SamplingOptions o;
  o.stopping.min_iterations = 40;
  const auto r = rave::sdk::run_sampling(est, rave::sdk::InlierCountScore{0.15}, o, 1);
  EXPECT_EQ(r.stats.iterations, 40u);
  EXPECT_EQ(r.stats.termination, RAVE_TERMINATION_CONFIDENCE_REACHED);
}

TEST(SamplingLoop, AdaptiveIsCappedByMaxIterations) {
  MockEstimator est;
  est.supported = 30;  // w = 0.1 needs 11508 samples
  SamplingOptions o;
  o.stopping.max_iterations = 500;
  const auto r = rave::sdk::run_sampling(est, rave::sdk::InlierCountScore{0.15}, o, 1);
  EXPECT_EQ(r.stats.iterations, 500u);
  EXPECT_EQ(r.stats.termination, RAVE_TERMINATION_MAX_ITERATIONS);
}

TEST(SamplingLoop, DegenerateSamplesAreCountedAndStillCostAnIteration) {
  MockEstimator est;
  est.degenerate_every = 3;  // samples 3, 6, ..., 87 are refused: 29 of 87
  const auto r = rave::sdk::run_sampling(est, rave::sdk::InlierCountScore{0.15}, fixed_count(), 1);
  EXPECT_EQ(r.stats.iterations, 87u);
  EXPECT_EQ(r.stats.degenerate_samples, 29u);
}

TEST(SamplingLoop, AllDegenerateGivesNoModel) {
  MockEstimator est;
  est.degenerate_every = 1;
  SamplingOptions o;
  o.stopping.max_iterations = 200;
  const auto r = rave::sdk::run_sampling(est, rave::sdk::InlierCountScore{0.15}, o, 1);
  EXPECT_FALSE(r.model.has_value());
  EXPECT_EQ(r.stats.iterations, 200u);
  EXPECT_EQ(r.stats.degenerate_samples, 200u);
}

// Hypothesis k (the k-th non-degenerate sample) explains 200 data when k == 5, else 100;
// without a refit the returned model is the hypothesis itself.
struct OneGoodHypothesis : MockEstimator {
  double residual(uint32_t i, const Model& m) const {
    return i < (m == 5.0 ? 200u : 100u) ? 0.0 : 100.0;
  }
  std::optional<Model> refine(std::span<const uint32_t>) const { return std::nullopt; }
};

TEST(SamplingLoop, KeepsTheBestHypothesisNotTheLast) {
  OneGoodHypothesis est;
  const auto r = rave::sdk::run_sampling(est, rave::sdk::InlierCountScore{0.15}, fixed_count(), 1);
  ASSERT_TRUE(r.model.has_value());
  EXPECT_EQ(*r.model, 5.0);
  EXPECT_EQ(r.inliers.size(), 200u);
}

TEST(SamplingLoop, KeepsTheFirstOfTiedHypotheses) {
  struct NoRefit : MockEstimator {
    std::optional<Model> refine(std::span<const uint32_t>) const { return std::nullopt; }
  } est;
  const auto r = rave::sdk::run_sampling(est, rave::sdk::InlierCountScore{0.15}, fixed_count(), 1);
  ASSERT_TRUE(r.model.has_value());
  EXPECT_EQ(*r.model, 1.0);
}

TEST(SamplingLoop, LocalOptimisationRefitsOnlyWhenEnabled) {
  MockEstimator off, on;
  rave::sdk::run_sampling(off, rave::sdk::InlierCountScore{0.15}, fixed_count(), 1);
  EXPECT_EQ(off.refine_calls, 1u);  // the final refit only
  SamplingOptions o = fixed_count();
  o.local_optimization.enabled = true;
  rave::sdk::run_sampling(on, rave::sdk::InlierCountScore{0.15}, o, 1);
  EXPECT_GT(on.refine_calls, 1u);
}

TEST(SamplingOptionsValidation, NamesTheBadKey) {
  SamplingOptions o;
  o.stopping.min_iterations = 10;
  o.stopping.max_iterations = 5;
  try {
    rave::sdk::validate(o);
    FAIL() << "min_iterations > max_iterations was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("min_iterations"), std::string::npos) << e.what();
  }
  o = SamplingOptions{};
  o.prior.min_support = 1.5;
  EXPECT_THROW(rave::sdk::validate(o), std::invalid_argument);
}

}  // namespace

// The mode likelihood's sum of log s_i^2 is taken over products of scales: it must equal the
// plain sum of logarithms, also where a product would leave the range of a double.
TEST(LogScaleSum, EqualsTheSumOfLogsAlsoForExtremeScales) {
  std::vector<double> typical, extreme;
  for (int i = 0; i < 37; ++i) {
    typical.push_back(0.02 + 0.011 * i);  // 0.02-0.42 m/s, 2 full blocks + 5
    extreme.push_back(i % 3 == 0 ? 1e-250 : i % 3 == 1 ? 1e250 : 0.5);
  }
  for (const auto* scales : {&typical, &extreme}) {
    double expected = 0.0;
    for (double s : *scales) expected += 2.0 * std::log(s);
    EXPECT_NEAR(rave::sdk::log_scale_sum(*scales), expected, 1e-12 * std::abs(expected) + 1e-12);
  }
  EXPECT_EQ(rave::sdk::log_scale_sum({}), 0.0);
}

// The prediction's own mode stays the prediction's while its refit lies within twice the merge
// distance of it: a prediction lags behind an accelerating car (radarscenes radar4: the static
// scene 0.16 m/s from it at merge distance 0.15). Further off, the refit has slid to something
// else. (The mock has no covariance, so only the distance decides.)
TEST(AnchoredMode, StaysThePredictionsWithinTwiceTheMergeDistance) {
  const MockEstimator estimator;
  const double prior = 10.0, merge = 0.15;
  auto stays = [&](double v) {
    const rave::sdk::SampledMode<double> mode{v, {}, {0, 1, 2, 3}};
    return rave::sdk::detail::stays_at_prior(estimator, mode, prior, merge);
  };
  EXPECT_TRUE(stays(prior + 0.05));
  EXPECT_TRUE(stays(prior - 0.16));
  EXPECT_TRUE(stays(prior + 0.29));
  EXPECT_FALSE(stays(prior + 0.31));
  EXPECT_FALSE(stays(prior - 1.0));
}
