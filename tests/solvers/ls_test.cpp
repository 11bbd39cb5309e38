// Tests of the closed-form least-squares solver plugin `ls` (LS and WLS).
#include <gtest/gtest.h>

#include <cmath>

#include "rave/sdk/random.hpp"
#include "rave/synthetic.hpp"
#include "solver_harness.hpp"

namespace {

using rave::test::Config;
using rave::test::scan_of;
using rave::test::SolverPlugin;

TEST(LeastSquares, NoiseFreeScanGivesTheTruth) {
  SolverPlugin ls("ls", "ls");
  const auto data = scan_of(3, 0.0, 0.0, 7);
  const auto out = ls.solve({}, data.scan, 3, Eigen::Vector3d::Zero());
  ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
  EXPECT_NEAR((out.velocity - data.velocity).norm(), 0.0, 1e-10);
  EXPECT_NEAR(out.stats.final_cost, 0.0, 1e-18);
  EXPECT_EQ(out.stats.termination, RAVE_TERMINATION_CLOSED_FORM);
}

TEST(LeastSquares, UsesOnlyTheInliersOfTheMask) {
  SolverPlugin ls("ls", "ls");
  const auto data = scan_of(3, 0.0, 0.3, 8);
  const auto all = ls.solve({}, data.scan, 3, Eigen::Vector3d::Zero());
  const auto masked = ls.solve({}, data.scan, 3, Eigen::Vector3d::Zero(), &data.is_inlier);
  ASSERT_EQ(masked.status, RAVE_STATUS_OK) << masked.error;
  EXPECT_GT((all.velocity - data.velocity).norm(), 0.1);  // the outliers do pull plain LS
  EXPECT_NEAR((masked.velocity - data.velocity).norm(), 0.0, 1e-10);
}

TEST(LeastSquares, TwoDimensionalScanHasZeroVzAndNanZCovariance) {
  SolverPlugin ls("ls", "ls");
  const auto data = scan_of(2, 0.05, 0.0, 9);
  const auto out = ls.solve({}, data.scan, 2, Eigen::Vector3d::Zero());
  ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
  EXPECT_EQ(out.velocity.z(), 0.0);
  EXPECT_NEAR(out.velocity.x(), data.velocity.x(), 0.05);
  EXPECT_NEAR(out.velocity.y(), data.velocity.y(), 0.05);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(std::isnan(out.covariance(2, k)));
    EXPECT_TRUE(std::isnan(out.covariance(k, 2)));
  }
  EXPECT_TRUE((out.covariance.topLeftCorner<2, 2>().allFinite()));
}

// Repeats one geometry with fresh Doppler noise: the spread of the estimates must match the
// reported covariance. 1000 trials estimate a variance to ~4.5 % (sqrt(2/1000)); 15 % leaves
// more than three standard errors.
TEST(LeastSquares, CovarianceMatchesMonteCarloSpread) {
  SolverPlugin ls("ls", "ls");
  const double sigma = 0.1;
  auto data = scan_of(3, 0.0, 0.0, 10, 60);
  const std::vector<double> clean = data.scan.doppler;
  rave::sdk::SplitMix64 rng(1234);
  const int trials = 1000;
  std::vector<Eigen::Vector3d> estimates;
  Eigen::Matrix3d mean_reported = Eigen::Matrix3d::Zero();
  for (int t = 0; t < trials; ++t) {
    for (std::size_t i = 0; i < clean.size(); ++i) {
      data.scan.doppler[i] = clean[i] + sigma * rng.normal();
    }
    const auto out = ls.solve({}, data.scan, 3, Eigen::Vector3d::Zero());
    ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
    estimates.push_back(out.velocity);
    mean_reported += out.covariance / trials;
  }
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  for (const auto& v : estimates) {
    spread += (v - data.velocity) * (v - data.velocity).transpose() / trials;
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(spread(k, k) / mean_reported(k, k), 1.0, 0.15) << "axis " << k;
  }
  // Off-diagonal terms, compared as correlations.
  for (int r = 0; r < 3; ++r) {
    for (int c = r + 1; c < 3; ++c) {
      const double empirical = spread(r, c) / std::sqrt(spread(r, r) * spread(c, c));
      const double reported =
          mean_reported(r, c) / std::sqrt(mean_reported(r, r) * mean_reported(c, c));
      EXPECT_NEAR(empirical, reported, 0.1) << r << "," << c;
    }
  }
}

TEST(LeastSquares, SnrWeightsGiveTheWeightedSolution) {
  SolverPlugin ls("ls", "ls");
  const auto data = scan_of(3, 0.1, 0.0, 11);
  const auto out =
      ls.solve({{"weights", std::string("snr")}}, data.scan, 3, Eigen::Vector3d::Zero());
  ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
  // The same weights handed over by the host: SNR [dB] / its mean.
  double mean = 0;
  for (double s : data.scan.snr) mean += s / data.scan.snr.size();
  std::vector<double> w;
  for (double s : data.scan.snr) w.push_back(s / mean);
  const auto host = ls.solve({}, data.scan, 3, Eigen::Vector3d::Zero(), nullptr, &w);
  ASSERT_EQ(host.status, RAVE_STATUS_OK) << host.error;
  EXPECT_NEAR((out.velocity - host.velocity).norm(), 0.0, 1e-12);
  EXPECT_NEAR(out.stats.final_cost, host.stats.final_cost, 1e-12);
  const auto unweighted = ls.solve({}, data.scan, 3, Eigen::Vector3d::Zero());
  EXPECT_GT((out.velocity - unweighted.velocity).norm(), 1e-6);  // the weights matter
}

TEST(LeastSquares, RefusesARobustLossNamingTheKey) {
  SolverPlugin ls("ls", "ls");
  const auto created =
      ls.try_create({{"weights", std::string("none")}, {"loss", std::string("cauchy")}});
  EXPECT_EQ(created.status, RAVE_STATUS_INVALID_CONFIG);
  EXPECT_FALSE(created.refused_but_set_out);
  EXPECT_EQ(created.entry_index, 1);
  EXPECT_NE(created.message.find("'loss'"), std::string::npos) << created.message;
  EXPECT_NE(created.message.find("bfgs"), std::string::npos) << created.message;
}

TEST(LeastSquares, TooFewInliersAndDegenerateGeometryAreReported) {
  SolverPlugin ls("ls", "ls");
  const auto data = scan_of(3, 0.05, 0.0, 12, 10);
  std::vector<uint8_t> two(10, 0);
  two[0] = two[1] = 1;
  const auto few = ls.solve({}, data.scan, 3, Eigen::Vector3d::Zero(), &two);
  EXPECT_EQ(few.status, RAVE_STATUS_TOO_FEW_DETECTIONS) << few.error;
  // Every detection on one ray: rank 1.
  rave::Scan line;
  for (int i = 1; i <= 10; ++i) {
    line.x.push_back(i);
    line.y.push_back(0.5 * i);
    line.z.push_back(0.1 * i);
    line.doppler.push_back(-1.0);
  }
  const auto degenerate = ls.solve({}, line, 3, Eigen::Vector3d::Zero());
  EXPECT_EQ(degenerate.status, RAVE_STATUS_DEGENERATE) << degenerate.error;
}

}  // namespace
