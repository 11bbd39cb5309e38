// The whole pipeline with the built ransac and ls plugins on synthetic scans.
#include "rave/pipeline/pipeline.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "rave/config.hpp"
#include "rave/synthetic.hpp"

namespace {

class PipelineTest : public ::testing::Test {
 protected:
  void SetUp() override { registry_.load_path({RAVE_BUILD_PLUGIN_DIR}); }

  rave::Config config(const std::string& extra = "") const {
    return rave::parse_config(
        "[rejector]\nplugin = \"ransac\"\n[solver]\nplugin = \"ls\"\n" + extra, "test.toml");
  }

  rave::PluginRegistry registry_;
};

TEST_F(PipelineTest, RecoversTheVelocityOfA3dScanWithOutliers) {
  rave::synthetic::ScanSpec spec;
  spec.outlier_fraction = 0.3;
  spec.seed = 7;
  const auto s = rave::synthetic::make_scan(spec);
  rave::Pipeline pipeline(config(), registry_);
  const rave::ScanEstimate e = pipeline.process(s.scan, 0);
  ASSERT_EQ(e.status, rave::EstimateStatus::ok) << e.failure;
  EXPECT_EQ(e.dimensions, 3);
  // 210 inliers with 0.05 m/s noise: the LS error is ~0.05 / sqrt(210 / 3) per axis = 0.006,
  // worse for vz (elevation spread +-20 deg); 0.05 m/s is a > 3 sigma bound on every axis.
  EXPECT_NEAR(e.velocity.x(), s.velocity.x(), 0.05);
  EXPECT_NEAR(e.velocity.y(), s.velocity.y(), 0.05);
  EXPECT_NEAR(e.velocity.z(), s.velocity.z(), 0.1);
  EXPECT_EQ(e.points, 300u);
  EXPECT_GE(e.inliers, 200u);
  EXPECT_TRUE(std::isfinite(e.covariance(2, 2)));
}

TEST_F(PipelineTest, TwoDimensionalScanReportsVzZeroAndUnobservable) {
  rave::synthetic::ScanSpec spec;
  spec.dimensions = 2;
  spec.outlier_fraction = 0.2;
  const auto s = rave::synthetic::make_scan(spec);
  rave::Pipeline pipeline(config(), registry_);
  const rave::ScanEstimate e = pipeline.process(s.scan, 0);
  ASSERT_EQ(e.status, rave::EstimateStatus::ok) << e.failure;
  EXPECT_EQ(e.dimensions, 2);
  EXPECT_EQ(e.velocity.z(), 0.0);
  EXPECT_TRUE(std::isnan(e.covariance(2, 2)));
  EXPECT_TRUE(std::isfinite(e.covariance(0, 0)));
  EXPECT_NEAR(e.velocity.x(), s.velocity.x(), 0.05);
}

TEST_F(PipelineTest, TooFewDetectionsFailWithoutANumber) {
  rave::synthetic::ScanSpec spec;
  spec.detections = 3;
  const auto s = rave::synthetic::make_scan(spec);
  rave::Pipeline pipeline(config(), registry_);
  const rave::ScanEstimate e = pipeline.process(s.scan, 0);
  EXPECT_EQ(e.status, rave::EstimateStatus::failed);
  EXPECT_TRUE(e.velocity.hasNaN());
  EXPECT_THAT(e.failure, ::testing::HasSubstr("at least 4 needed"));
  rave::Scan empty;
  EXPECT_EQ(pipeline.process(empty, 1).status, rave::EstimateStatus::failed);
}

TEST_F(PipelineTest, DegenerateGeometryFails) {
  // Every detection straight ahead: only vx is observable.
  rave::Scan scan;
  for (int i = 0; i < 50; ++i) {
    scan.x.push_back(5.0 + i);
    scan.y.push_back(0.0);
    scan.z.push_back(0.0);
    scan.doppler.push_back(-2.0);
  }
  rave::Pipeline pipeline(config(), registry_);
  const rave::ScanEstimate e = pipeline.process(scan, 0);
  EXPECT_EQ(e.status, rave::EstimateStatus::failed);
  EXPECT_TRUE(e.velocity.hasNaN());
}

TEST_F(PipelineTest, StandstillIsReportedAsZeroVelocity) {
  rave::synthetic::ScanSpec spec;
  spec.velocity.setZero();
  spec.doppler_noise = 0.01;
  const auto s = rave::synthetic::make_scan(spec);
  rave::Pipeline pipeline(config("[zero_velocity]\nsigma = 0.02\n"), registry_);
  const rave::ScanEstimate e = pipeline.process(s.scan, 0);
  EXPECT_EQ(e.status, rave::EstimateStatus::zero_velocity);
  EXPECT_EQ(e.velocity, Eigen::Vector3d::Zero());
  EXPECT_NEAR(e.covariance(0, 0), 0.02 * 0.02, 1e-15);
}

TEST_F(PipelineTest, FilterRejectsAnImpossibleJumpAndKeepsTheLastAccepted) {
  rave::Pipeline pipeline(config(), registry_);
  rave::synthetic::ScanSpec spec;
  spec.velocity = {5, 0, 0};
  auto a = rave::synthetic::make_scan(spec);
  a.scan.stamp = 0.0;
  EXPECT_EQ(pipeline.process(a.scan, 0).status, rave::EstimateStatus::ok);
  spec.velocity = {9, 0, 0};  // 4 m/s in 0.1 s = 40 m/s^2
  spec.seed = 2;
  auto b = rave::synthetic::make_scan(spec);
  b.scan.stamp = 0.1;
  const rave::ScanEstimate e = pipeline.process(b.scan, 1);
  EXPECT_EQ(e.status, rave::EstimateStatus::rejected);
  EXPECT_NEAR(e.velocity.x(), 9.0, 0.1);  // the refused estimate is still reported
}

TEST_F(PipelineTest, SameSeedSameBits) {
  rave::synthetic::ScanSpec spec;
  spec.outlier_fraction = 0.5;
  const auto s = rave::synthetic::make_scan(spec);
  rave::Pipeline p1(config(), registry_), p2(config(), registry_);
  const auto e1 = p1.process(s.scan, 3), e2 = p2.process(s.scan, 3);
  EXPECT_EQ(e1.velocity, e2.velocity);
  EXPECT_EQ(e1.inlier_mask, e2.inlier_mask);
}

TEST_F(PipelineTest, NanDetectionFailsTheScanNamingTheRejector) {
  rave::synthetic::ScanSpec spec;
  auto s = rave::synthetic::make_scan(spec);
  s.scan.doppler[10] = NAN;
  rave::Pipeline pipeline(config(), registry_);
  const rave::ScanEstimate e = pipeline.process(s.scan, 0);
  EXPECT_EQ(e.status, rave::EstimateStatus::failed);
  EXPECT_THAT(e.failure, ::testing::HasSubstr("ransac"));
}

TEST_F(PipelineTest, EveryShippedConfigMakesAPipeline) {
  // Catches a config that names a missing plugin or an option a plugin no longer accepts.
  // Paths joined with / : GCC 12 at -O3 warns falsely (-Warray-bounds) on std::string + literal.
  const std::filesystem::path source(RAVE_SOURCE_DIR);
  std::vector<std::filesystem::path> configs = {source / "configs/default.toml"};
  for (const auto& f : std::filesystem::directory_iterator(source / "configs/paper")) {
    configs.push_back(f.path());
  }
  ASSERT_GE(configs.size(), 10u);
  rave::synthetic::ScanSpec spec;
  spec.outlier_fraction = 0.2;
  const auto s = rave::synthetic::make_scan(spec);
  for (const auto& file : configs) {
    SCOPED_TRACE(file.string());
    const rave::Config config = rave::load_config(file);
    rave::Pipeline pipeline(config, registry_);
    const rave::ScanEstimate e = pipeline.process(s.scan, 0);
    ASSERT_EQ(e.status, rave::EstimateStatus::ok) << e.failure;
    EXPECT_NEAR(e.velocity.x(), s.velocity.x(), 0.05);
  }
}

TEST_F(PipelineTest, WithoutARejectorTheSolverStartsFromTheLastAcceptedEstimate) {
  // A coherent mover holding 45 % of the scan: LS over everything is pulled far off, and Cauchy
  // started there can stay in the mover's basin; started from the previous scan's estimate
  // (the truth here) it converges to the static scene. Started from LS it ends on the mover
  // (checked by disabling the rule: the filter then rejects the scan).
  rave::Pipeline pipeline(rave::parse_config("[rejector]\nplugin = \"none\"\n[solver]\n"
                                             "plugin = \"bfgs\"\nloss = \"cauchy\"\n",
                                             "test.toml"),
                          registry_);
  rave::synthetic::ScanSpec spec;
  spec.velocity = {6.0, -1.0, 0.0};
  spec.outlier_fraction = 0.0;
  auto first = rave::synthetic::make_scan(spec);
  first.scan.stamp = 0.0;
  ASSERT_EQ(pipeline.process(first.scan, 0).status, rave::EstimateStatus::ok);
  spec.outlier_fraction = 0.45;
  spec.outlier_model = rave::synthetic::OutlierModel::coherent_mover;
  spec.mover_velocity = {2.0, 2.0, 0.0};
  spec.seed = 5;
  auto second = rave::synthetic::make_scan(spec);
  second.scan.stamp = 0.1;
  const rave::ScanEstimate e = pipeline.process(second.scan, 1);
  ASSERT_EQ(e.status, rave::EstimateStatus::ok) << e.failure;
  EXPECT_NEAR(e.velocity.x(), 6.0, 0.05);
  EXPECT_NEAR(e.velocity.y(), -1.0, 0.05);
}

}  // namespace
