#include "rave/eval/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "rave/sdk/random.hpp"

namespace {

double mean_of(const std::vector<double>& values, std::span<const std::size_t> indices) {
  double sum = 0.0;
  for (std::size_t i : indices) sum += values[i];
  return sum / static_cast<double>(indices.size());
}

}  // namespace

TEST(Statistics, StudentTQuantilesMatchTheTables) {
  // Two-sided 95 % critical values (any table of Student's t, e.g. scipy.stats.t.ppf).
  EXPECT_NEAR(rave::student_t_quantile(0.975, 1), 12.706204736174707, 1e-9);
  EXPECT_NEAR(rave::student_t_quantile(0.975, 4), 2.7764451051977987, 1e-9);
  EXPECT_NEAR(rave::student_t_quantile(0.975, 9), 2.2621571627409915, 1e-9);
  EXPECT_NEAR(rave::student_t_quantile(0.95, 10), 1.8124611228107335, 1e-9);
  EXPECT_NEAR(rave::normal_cdf(1.959963984540054), 0.975, 1e-12);
}

TEST(Statistics, MeanIntervalIsTheTInterval) {
  const std::vector<double> rmse = {1, 2, 3, 4, 5, NAN};  // the NaN (no scored scan) is left out
  const rave::MeanInterval m = rave::mean_interval(rmse);
  EXPECT_EQ(m.n, 5u);
  EXPECT_DOUBLE_EQ(m.mean, 3.0);
  // t(0.975, 4) sqrt(2.5) / sqrt(5)
  EXPECT_NEAR(m.half_width, 1.9632431614775607, 1e-9);
  EXPECT_NEAR(m.low(), 3.0 - 1.9632431614775607, 1e-9);
}

TEST(Statistics, OneRunHasAZeroWidthIntervalAndNoneIsNaN) {
  const std::vector<double> one = {0.25};
  EXPECT_DOUBLE_EQ(rave::mean_interval(one).half_width, 0.0);
  EXPECT_TRUE(std::isnan(rave::mean_interval(std::vector<double>{}).mean));
  const std::vector<double> same = {0.5, 0.5, 0.5};  // a deterministic method run three times
  EXPECT_DOUBLE_EQ(rave::mean_interval(same).half_width, 0.0);
}

TEST(Statistics, WilcoxonOnSmallCasesByHand) {
  struct Case {
    std::vector<double> differences;
    std::size_t n;
    double w_plus, z, p_value;
  };
  const std::vector<Case> cases = {
      // No ties: ranks 1..6; W+ = 1 + 3 + 4 + 6 = 14, E = 10.5, Var = 6 7 13 / 24 = 22.75.
      {{1, -2, 3, 4, -5, 6}, 6, 14.0, 3.5 / std::sqrt(22.75), 0.4630710150145881},
      // 0 dropped; |d| = 1, 1, 2, 2, 3 -> ranks 1.5, 1.5, 3.5, 3.5, 5; W+ = 1.5 + 3.5 + 3.5 =
      // 8.5; Var = 5 6 11 / 24 - ((2^3 - 2) + (2^3 - 2)) / 48 = 13.5 (the tie correction).
      {{0, 1, -1, 2, 2, -3}, 5, 8.5, 1.0 / std::sqrt(13.5), 0.7854947471183542},
  };
  for (const Case& c : cases) {
    const rave::WilcoxonResult w = rave::wilcoxon_signed_rank(c.differences);
    EXPECT_EQ(w.n, c.n);
    EXPECT_DOUBLE_EQ(w.w_plus, c.w_plus);
    EXPECT_NEAR(w.z, c.z, 1e-12);
    EXPECT_NEAR(w.p_value, c.p_value, 1e-9);  // 2 (1 - Phi(|z|))
  }
}

TEST(Statistics, WilcoxonFindsAShiftAndNothingInNoDifference) {
  std::vector<double> shifted;
  for (int i = 0; i < 40; ++i) shifted.push_back(0.1 + 0.05 * std::sin(i));
  EXPECT_LT(rave::wilcoxon_signed_rank(shifted).p_value, 1e-6);
  EXPECT_GT(rave::wilcoxon_signed_rank(shifted).z, 0.0);
  const std::vector<double> zeros(5, 0.0);
  EXPECT_EQ(rave::wilcoxon_signed_rank(zeros).n, 0u);
  EXPECT_TRUE(std::isnan(rave::wilcoxon_signed_rank(zeros).p_value));
}

TEST(Statistics, BlockBootstrapIsDeterministicAndDrawsConsecutiveBlocks) {
  std::vector<double> series(100);
  std::iota(series.begin(), series.end(), 0.0);
  std::size_t blocks_checked = 0;
  const auto statistic = [&](std::span<const std::size_t> idx) {
    EXPECT_EQ(idx.size(), series.size());
    for (std::size_t at = 0; at < idx.size(); at += 10, ++blocks_checked) {
      for (std::size_t k = 1; k < 10; ++k) EXPECT_EQ(idx[at + k], idx[at] + k);
    }
    return mean_of(series, idx);
  };
  const rave::BootstrapInterval a = rave::moving_block_bootstrap(100, statistic);
  const rave::BootstrapInterval b = rave::moving_block_bootstrap(100, statistic);
  EXPECT_EQ(a.block_length, 10u);  // ceil(sqrt(100))
  EXPECT_GT(blocks_checked, 0u);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  const rave::BootstrapInterval other = rave::moving_block_bootstrap(100, statistic, {.seed = 2});
  EXPECT_NE(a.low, other.low);
  EXPECT_LT(a.low, 49.5);
  EXPECT_GT(a.high, 49.5);
}

TEST(Statistics, BlockBootstrapOfAMeanHasTheNormalWidth) {
  // Independent N(0, 1) values and blocks of one: the interval of the mean is about
  // +-1.96 / sqrt(n) (the bootstrap's own spread over 4000 resamples is a few percent).
  rave::sdk::SplitMix64 rng(7);
  std::vector<double> series(400);
  for (std::size_t i = 0; i < series.size(); i += 2) {  // Box-Muller
    const double u1 = (static_cast<double>(rng.next() >> 11) + 0.5) * 0x1p-53;
    const double u2 = (static_cast<double>(rng.next() >> 11) + 0.5) * 0x1p-53;
    series[i] = std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
    series[i + 1] = std::sqrt(-2 * std::log(u1)) * std::sin(2 * M_PI * u2);
  }
  const double sample_mean = std::accumulate(series.begin(), series.end(), 0.0) / 400.0;
  const rave::BootstrapInterval i = rave::moving_block_bootstrap(
      series.size(), [&](std::span<const std::size_t> idx) { return mean_of(series, idx); },
      {.resamples = 4000, .block_length = 1});
  EXPECT_NEAR((i.high - i.low) / 2.0, 1.96 / std::sqrt(400.0), 0.15 * 1.96 / 20.0);
  EXPECT_NEAR((i.high + i.low) / 2.0, sample_mean, 0.02);
}

TEST(Statistics, BlockBootstrapOfTheWholeSeriesHasNoSpread) {
  const std::vector<double> series = {1, 5, 2, 8};
  const rave::BootstrapInterval i = rave::moving_block_bootstrap(
      4, [&](std::span<const std::size_t> idx) { return mean_of(series, idx); },
      {.block_length = 4});
  EXPECT_DOUBLE_EQ(i.low, 4.0);
  EXPECT_DOUBLE_EQ(i.high, 4.0);
  EXPECT_TRUE(std::isnan(rave::moving_block_bootstrap(0, [](auto) { return 1.0; }).low));
}

TEST(Statistics, ScanErrorNormsFollowEvaluatesScoring) {
  const std::vector<rave::TruthSample> truth = {{0.0, {1, 0, 0.5}}, {2.0, {1, 0, 0.5}}};
  const std::vector<rave::EstimateForEval> planar = {
      {0.0, rave::EstimateStatus::ok, {1.3, 0.4, 0}, false},
      {1.0, rave::EstimateStatus::rejected, {9, 9, 0}, false},  // not emitted
      {3.0, rave::EstimateStatus::ok, {1, 0, 0}, false}};       // after the truth
  const std::vector<double> norms = rave::scan_error_norms(planar, truth);
  ASSERT_EQ(norms.size(), 3u);
  EXPECT_NEAR(norms[0], 0.5, 1e-12);  // 2-D: vz is not scored
  EXPECT_TRUE(std::isnan(norms[1]));
  EXPECT_TRUE(std::isnan(norms[2]));
  const std::vector<rave::EstimateForEval> spatial = {
      {1.0, rave::EstimateStatus::zero_velocity, {1, 0, 0}, true}};
  EXPECT_NEAR(rave::scan_error_norms(spatial, truth)[0], 0.5, 1e-12);
  // The RMSE of the norms is the root of the sum of the per-axis squared RMSEs.
  const rave::EvalSummary s = rave::evaluate(planar, truth);
  EXPECT_NEAR(norms[0], std::hypot(s.errors.rmse.x(), s.errors.rmse.y()), 1e-12);
}

// The value at index n / 2 in order: the middle of an odd count, the upper middle of an even
// one, never an interpolation; NaN for no values.
TEST(Statistics, UpperMedianIsTheUpperMiddleValue) {
  std::vector<double> odd = {5.0, -1.0, 3.0, 9.0, 0.5};
  EXPECT_EQ(rave::upper_median(odd), 3.0);
  std::vector<double> even = {4.0, 1.0, 3.0, 2.0};
  EXPECT_EQ(rave::upper_median(even), 3.0);
  std::vector<double> none;
  EXPECT_TRUE(std::isnan(rave::upper_median(none)));
}
