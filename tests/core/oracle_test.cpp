#include "rave/eval/oracle.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "rave/synthetic.hpp"

namespace rave {
namespace {

synthetic::LabeledScan labelled_scan(double noise, double outliers, uint64_t seed, int dims = 3) {
  synthetic::ScanSpec spec;
  spec.detections = 150;
  spec.dimensions = dims;
  spec.doppler_noise = noise;
  spec.outlier_fraction = outliers;
  spec.seed = seed;
  return synthetic::make_scan(spec);
}

TEST(Oracle, NoiseFreeStaticsGiveTheTruthWhateverTheMovers) {
  const auto s = labelled_scan(0.0, 0.4, 3);
  const ScanEstimate e = oracle_estimate(s.scan);
  ASSERT_EQ(e.status, EstimateStatus::ok) << e.failure;
  EXPECT_EQ(e.dimensions, 3);
  EXPECT_EQ(e.inliers, 90u);  // 60 % of 150 are static
  EXPECT_NEAR((e.velocity - s.velocity).norm(), 0.0, 1e-9);
  EXPECT_NEAR(e.covariance(0, 0), 0.0, 1e-12);
}

TEST(Oracle, PlanarScanIsTwoDimensional) {
  const auto s = labelled_scan(0.05, 0.2, 4, 2);
  const ScanEstimate e = oracle_estimate(s.scan);
  ASSERT_EQ(e.status, EstimateStatus::ok);
  EXPECT_EQ(e.dimensions, 2);
  EXPECT_EQ(e.velocity.z(), 0.0);
  EXPECT_TRUE(std::isnan(e.covariance(2, 2)));
  EXPECT_GT(e.covariance(0, 0), 0.0);
}

// Its covariance is honest: over many scans the mean NEES is the degrees of freedom (the
// standard error of the mean of 400 chi-square(3) draws is 0.12).
TEST(Oracle, CovarianceIsConsistentOverManyScans) {
  double nees = 0.0;
  const int scans = 400;
  for (int k = 0; k < scans; ++k) {
    const auto s = labelled_scan(0.08, 0.3, 100 + k);
    const ScanEstimate e = oracle_estimate(s.scan);
    ASSERT_EQ(e.status, EstimateStatus::ok);
    const Eigen::Vector3d err = e.velocity - s.velocity;
    nees += err.dot(e.covariance.inverse() * err);
  }
  EXPECT_NEAR(nees / scans, 3.0, 0.45);
}

TEST(Oracle, FailsWithAReasonWithoutLabelsOrStatics) {
  auto s = labelled_scan(0.05, 0.0, 5);
  Scan unlabelled = s.scan;
  unlabelled.label.clear();
  EXPECT_EQ(oracle_estimate(unlabelled).status, EstimateStatus::failed);
  EXPECT_NE(oracle_estimate(unlabelled).failure.find("no static/moving labels"), std::string::npos);
  Scan few = s.scan;
  for (std::size_t i = 3; i < few.size(); ++i) few.label[i] = 0;
  EXPECT_EQ(oracle_estimate(few).failure, "oracle: 3 static detections, expected >= 4");
}

io::EstimateRow row(double stamp, double vx, double vy, double vz, const char* status = "ok",
                    double sigma = NAN) {
  io::EstimateRow r;
  r.stamp = stamp;
  r.status = *io::parse_status(status);
  r.velocity = {vx, vy, vz};
  r.sigma.setConstant(sigma);
  return r;
}

TEST(Oracle, ComparisonGivesRatiosCatastrophicScansAndNees) {
  const std::vector<TruthSample> truth{
      {0.0, {1, 0, 0}}, {1.0, {1, 0, 0}}, {2.0, {1, 0, 0}}, {3.0, {1, 0, 0}}};
  // Oracle errors: 0.1 on vx on every scan.
  const std::vector<io::EstimateRow> oracle{
      row(0, 1.1, 0, 0, "ok", 0.1), row(1, 1.1, 0, 0, "ok", 0.1), row(2, 1.1, 0, 0, "ok", 0.1),
      row(3, 1.1, 0, 0, "failed")};
  // Estimate errors: 0.2 vx; 0.2 vx; 0.6 vy (catastrophic: > 0.3 and > 5 x 0.1); scan 3 has no
  // oracle and is not scored.
  const std::vector<io::EstimateRow> estimates{row(0, 1.2, 0, 0, "ok", 0.2),
                                               row(1, 1.2, 0, 0, "ok", 0.2),
                                               row(2, 1.0, 0.6, 0, "ok", 0.2), row(3, 5, 5, 5)};
  const OracleComparison c = compare_to_oracle(estimates, oracle, truth);
  EXPECT_EQ(c.paired, 3u);
  EXPECT_EQ(c.dof, 3);
  EXPECT_NEAR(c.axis_ratio.x(), std::sqrt(0.08 / 3) / 0.1, 1e-9);
  EXPECT_TRUE(std::isinf(c.axis_ratio.y()));  // the oracle has no vy error at all
  EXPECT_NEAR(c.norm_rmse, std::sqrt((0.04 + 0.04 + 0.36) / 3), 1e-9);
  EXPECT_NEAR(c.norm_ratio, c.norm_rmse / 0.1, 1e-9);
  EXPECT_EQ(c.catastrophic, 1u);
  EXPECT_NEAR(c.catastrophic_rate, 1.0 / 3, 1e-12);
  EXPECT_EQ(c.nees_scans, 3u);
  EXPECT_NEAR(c.mean_nees, (1.0 + 1.0 + 9.0) / 3, 1e-9);
  EXPECT_NEAR(c.oracle_mean_nees, 1.0, 1e-9);
}

TEST(Oracle, ASmallErrorIsNotCatastrophicEvenFarAboveTheOracle) {
  const std::vector<TruthSample> truth{{0.0, {1, 0, 0}}, {1.0, {1, 0, 0}}};
  const std::vector<io::EstimateRow> oracle{row(0, 1.0, 0, 0), row(1, 1.001, 0, 0)};
  const std::vector<io::EstimateRow> estimates{row(0, 1.29, 0, 0), row(1, 1.31, 0, 0)};
  const OracleComparison c = compare_to_oracle(estimates, oracle, truth);
  EXPECT_EQ(c.catastrophic, 1u);  // only the scan above 0.3 m/s
  EXPECT_EQ(c.nees_scans, 0u);    // no sigmas
  EXPECT_TRUE(std::isnan(c.mean_nees));
}

TEST(Oracle, TwoDimensionalEstimatesIgnoreVz) {
  const std::vector<TruthSample> truth{{0.0, {1, 0, 0}}, {1.0, {1, 0, 0}}};
  io::EstimateRow e = row(0, 1.1, 0, 0.0), o = row(0, 1.05, 0, 0.0);
  e.vz_observable = o.vz_observable = false;
  e.sigma = {0.1, 0.1, NAN};
  const OracleComparison c = compare_to_oracle(std::vector{e}, std::vector{o}, truth);
  EXPECT_EQ(c.dof, 2);
  EXPECT_TRUE(std::isnan(c.axis_ratio.z()));
  EXPECT_NEAR(c.norm_ratio, 2.0, 1e-9);
  EXPECT_NEAR(c.mean_nees, 1.0, 1e-9);
}

TEST(Oracle, JsonGetsAnOracleMemberAndOptionsAreChecked) {
  const std::string json = append_oracle_json("{\"coverage\": 1}\n", OracleComparison{});
  EXPECT_EQ(json.rfind("{\"coverage\": 1, \"oracle\": {\"paired\": 0,", 0), 0u);
  EXPECT_EQ(json.back(), '\n');
  OracleOptions bad;
  bad.catastrophic_factor = 0.5;
  EXPECT_THROW(validate(bad), std::invalid_argument);
}

}  // namespace
}  // namespace rave
