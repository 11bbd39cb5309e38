// Tests of the closed-form total-least-squares solver plugin `tls` (TLS and WTLS).
#include <gtest/gtest.h>

#include <cmath>

#include "rave/synthetic.hpp"
#include "solver_harness.hpp"

namespace {

using rave::test::scan_of;
using rave::test::SolverPlugin;

TEST(TotalLeastSquares, NoiseFreeScanGivesTheTruth) {
  SolverPlugin tls("tls", "tls");
  for (int dims : {2, 3}) {
    const auto data = scan_of(dims, 0.0, 0.0, 21);
    for (const char* weights : {"none", "snr"}) {
      const auto out =
          tls.solve({{"weights", std::string(weights)}}, data.scan, dims, Eigen::Vector3d::Zero());
      ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
      EXPECT_NEAR((out.velocity - data.velocity).norm(), 0.0, 1e-10) << dims << "-D " << weights;
    }
  }
}

// TLS minimises the orthogonal distance, so in the common objective (L2 cost) it can only tie
// or lose against ls; on a noisy scan both are close to the truth.
TEST(TotalLeastSquares, NoisyScanIsCloseToLeastSquaresAndNotCheaper) {
  SolverPlugin tls("tls", "tls");
  SolverPlugin ls("ls", "ls");
  const auto data = scan_of(3, 0.1, 0.0, 22);
  const auto t = tls.solve({}, data.scan, 3, Eigen::Vector3d::Zero());
  const auto l = ls.solve({}, data.scan, 3, Eigen::Vector3d::Zero());
  ASSERT_EQ(t.status, RAVE_STATUS_OK) << t.error;
  EXPECT_LT((t.velocity - data.velocity).norm(), 0.1);
  EXPECT_LT((t.velocity - l.velocity).norm(), 0.05);
  EXPECT_GE(t.stats.final_cost, l.stats.final_cost * (1.0 - 1e-12));
  EXPECT_TRUE(t.covariance.allFinite());
}

TEST(TotalLeastSquares, TwoDimensionalScanHasZeroVzAndNanZCovariance) {
  SolverPlugin tls("tls", "tls");
  const auto data = scan_of(2, 0.05, 0.0, 23);
  const auto out = tls.solve({}, data.scan, 2, Eigen::Vector3d::Zero());
  ASSERT_EQ(out.status, RAVE_STATUS_OK) << out.error;
  EXPECT_EQ(out.velocity.z(), 0.0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(std::isnan(out.covariance(2, k)));
    EXPECT_TRUE(std::isnan(out.covariance(k, 2)));
  }
  EXPECT_TRUE((out.covariance.topLeftCorner<2, 2>().allFinite()));
}

TEST(TotalLeastSquares, RefusesARobustLoss) {
  SolverPlugin tls("tls", "tls");
  const auto created = tls.try_create({{"loss", std::string("huber")}});
  EXPECT_EQ(created.status, RAVE_STATUS_INVALID_CONFIG);
  EXPECT_EQ(created.entry_index, 0);
  EXPECT_NE(created.message.find("'loss'"), std::string::npos) << created.message;
}

}  // namespace
