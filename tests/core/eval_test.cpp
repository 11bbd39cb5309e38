#include "rave/eval.hpp"

#include <gtest/gtest.h>

#include <cmath>

TEST(Eval, InterpolatesTruthLinearly) {
  const std::vector<rave::TruthSample> truth = {{0.0, {0, 0, 0}}, {1.0, {2, -2, 0}}};
  EXPECT_NEAR(rave::interpolate_truth(truth, 0.25)->x(), 0.5, 1e-12);
  EXPECT_NEAR(rave::interpolate_truth(truth, 1.0)->y(), -2.0, 1e-12);
  EXPECT_FALSE(rave::interpolate_truth(truth, 1.5).has_value());
  EXPECT_FALSE(rave::interpolate_truth(truth, -0.1).has_value());
}

TEST(Eval, RmseMaeAndCoverageOverEmittedEstimates) {
  const std::vector<rave::TruthSample> truth = {
      {0.0, {1, 0, 0}}, {1.0, {1, 0, 0}}, {2.0, {1, 0, 0}}, {3.0, {1, 0, 0}}};
  const std::vector<rave::EstimateForEval> estimates = {
      {0.0, rave::EstimateStatus::ok, {1.1, 0, 0}, false},
      {1.0, rave::EstimateStatus::ok, {0.7, 0.4, 0}, false},
      {2.0, rave::EstimateStatus::rejected, {50, 50, 0}, false},  // not emitted: must not count
      {3.0, rave::EstimateStatus::failed, {NAN, NAN, NAN}, false}};
  const rave::EvalSummary s = rave::evaluate(estimates, truth);
  EXPECT_EQ(s.emitted, 2u);
  EXPECT_EQ(s.scored, 2u);
  EXPECT_DOUBLE_EQ(s.coverage, 0.5);
  EXPECT_NEAR(s.errors.rmse.x(), std::sqrt((0.01 + 0.09) / 2), 1e-12);
  EXPECT_NEAR(s.errors.rmse.y(), std::sqrt(0.16 / 2), 1e-12);
  EXPECT_NEAR(s.errors.mae.x(), 0.2, 1e-12);
  EXPECT_FALSE(s.errors.vz_observable);
  EXPECT_TRUE(std::isnan(s.errors.rmse.z()));
  EXPECT_EQ(s.rejected, 1u);
  EXPECT_EQ(s.failed, 1u);
}

TEST(Eval, InlierScoreCountsLabelledDetectionsOnly) {
  rave::Scan scan;
  scan.x = {1, 2, 3, 4, 5};
  scan.y = scan.z = {0, 0, 0, 0, 0};
  scan.doppler = {0.5, 0.5, 0.5, 0.5, 0.5};
  scan.label = {1, 1, 0, 0, -1};
  const std::vector<uint8_t> mask = {1, 0, 1, 0, 1};  // tp, fn, fp, tn, unlabelled
  rave::InlierScore score;
  EXPECT_TRUE(std::isnan(score.precision()));
  score.add(scan, mask);
  score.add(scan, mask);
  EXPECT_EQ(score.true_positives, 2u);
  EXPECT_EQ(score.false_positives, 2u);
  EXPECT_EQ(score.false_negatives, 2u);
  EXPECT_DOUBLE_EQ(score.precision(), 0.5);
  EXPECT_DOUBLE_EQ(score.recall(), 0.5);
}

TEST(Eval, StatusCountsComeFromTheEnum) {
  const std::vector<rave::EstimateForEval> estimates = {
      {0.0, rave::EstimateStatus::zero_velocity, {0, 0, 0}, true},
      {1.0, rave::EstimateStatus::zero_velocity, {0, 0, 0}, true},
      {2.0, rave::EstimateStatus::failed, {NAN, NAN, NAN}, true}};
  const rave::EvalSummary s = rave::evaluate(estimates, {});
  EXPECT_EQ(s.zero_velocity, 2u);
  EXPECT_EQ(s.emitted, 2u);
  EXPECT_EQ(s.failed, 1u);
  EXPECT_EQ(s.scored, 0u);
}
