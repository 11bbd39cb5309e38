#include "rave/eval.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "rave/eval/clock_offset.hpp"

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

// Coverage counts one truth row per scan: a truth of 2 rows against 4 emitted estimates, or one
// of another time span, gives no coverage to print (it was 200 % here, 4000 % on a real file),
// and the table says why.
TEST(Eval, CoverageIsNotMeasuredWithFewerTruthRowsThanEmittedEstimates) {
  const std::vector<rave::TruthSample> truth = {{10.0, {1, 0, 0}}, {11.0, {1, 0, 0}}};
  std::vector<rave::EstimateForEval> estimates;
  for (int k = 0; k < 4; ++k)
    estimates.push_back({0.1 * k, rave::EstimateStatus::ok, {1, 0, 0}, false});
  const rave::EvalSummary s = rave::evaluate(estimates, truth);
  EXPECT_TRUE(std::isnan(s.coverage));
  EXPECT_EQ(s.scored, 0u);
  const std::string table = rave::format_summary_table(s);
  EXPECT_NE(table.find("coverage n/a % (4 emitted of 2 truth rows; 0 scored)"), std::string::npos)
      << table;
  EXPECT_NE(table.find("more emitted estimates than truth rows"), std::string::npos);
  EXPECT_NE(table.find("no emitted estimate lies within the truth's time span"), std::string::npos);
  EXPECT_NE(rave::format_summary_json(s).find("\"coverage\": null"), std::string::npos);
  // As many truth rows as emitted estimates: a ratio again, 100 %.
  estimates.resize(2);
  EXPECT_DOUBLE_EQ(rave::evaluate(estimates, truth).coverage, 1.0);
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

namespace {

// A truth at 50 Hz whose velocity swings (vx = 8 + 3 sin t, vy = 0.5 cos t) for 20 s, and 13 Hz
// estimates equal to that truth `late` seconds later: the truth stamped late by `late`.
std::vector<rave::TruthSample> swinging_velocity() {
  std::vector<rave::TruthSample> truth;
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.02 * k;
    truth.push_back({t, {8.0 + 3.0 * std::sin(t), 0.5 * std::cos(t), 0.0}});
  }
  return truth;
}

std::vector<rave::EstimateForEval> estimates_of_truth_stamped_late(double late,
                                                                   double until = 20.0) {
  std::vector<rave::EstimateForEval> estimates;
  for (double t = 0.05; t < until; t += 1.0 / 13.0) {
    const double s = t + late;
    // vz is not observable (2-D): its value must not count.
    estimates.push_back(
        {t, rave::EstimateStatus::ok, {8.0 + 3.0 * std::sin(s), 0.5 * std::cos(s), 99.0}, false});
  }
  // Not emitted: must not count.
  estimates.push_back({10.01, rave::EstimateStatus::rejected, {50.0, 50.0, 0.0}, false});
  return estimates;
}

}  // namespace

// The tolerance: the 5 ms search step refined by a parabola, on a curve that is smooth and
// symmetric about its minimum to second order; the truth's linear interpolation between 50 Hz
// samples errs by at most h^2/8 |v''| = 1.5e-4 m/s, which moves the minimum by far less.
TEST(Eval, ClockOffsetIsTheShiftOfTheTruthThatMatchesTheEstimates) {
  const auto truth = swinging_velocity();
  const rave::ClockOffset late =
      rave::estimate_clock_offset(estimates_of_truth_stamped_late(0.12), truth);
  EXPECT_NEAR(late.offset, 0.12, 0.001);
  EXPECT_LT(late.rmse, 0.002);
  // As stamped the error is 0.12 s of the truth's change: 0.12 sqrt(9/2 + 0.25/2) m/s RMS.
  EXPECT_NEAR(late.rmse_as_stamped, 0.12 * std::sqrt(4.5 + 0.125), 0.01);
  // The rows are the emitted estimates with the truth at every shift of +-0.3 s: stamps
  // 0.05 + k / 13 in [0.3, 19.7], k = 4..255.
  EXPECT_EQ(late.rows, 252u);
  EXPECT_NEAR(rave::estimate_clock_offset(estimates_of_truth_stamped_late(-0.2), truth).offset,
              -0.2, 0.001);
  // Beyond the +-0.3 s searched, too few rows, no truth: not found.
  EXPECT_TRUE(
      std::isnan(rave::estimate_clock_offset(estimates_of_truth_stamped_late(0.5), truth).offset));
  const rave::ClockOffset few =
      rave::estimate_clock_offset(estimates_of_truth_stamped_late(0.12, 1.8), truth);
  EXPECT_EQ(few.rows, 19u);
  EXPECT_TRUE(std::isnan(few.offset));
  EXPECT_EQ(rave::estimate_clock_offset(estimates_of_truth_stamped_late(0.12), {}).rows, 0u);
}

TEST(Eval, OptionalPartsJoinTheSummaryJson) {
  EXPECT_EQ(rave::append_json_members("{\"a\": 1}\n", ", \"b\": 2"), "{\"a\": 1, \"b\": 2}\n");
  EXPECT_THROW(rave::append_json_members("no object", ", \"b\": 2"), std::invalid_argument);
}
