#include "rave/pipeline/mode_selection.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "msac_modes.hpp"
#include "rave/eval/oracle.hpp"
#include "rave/io/synthetic_source.hpp"
#include "rave/sdk/random.hpp"

namespace rave {
namespace {

Mode mode(double vx, double log_likelihood, uint32_t inliers, double sigma = 0.03) {
  Mode m;
  m.velocity = {vx, 0.0, 0.0};
  m.covariance = sigma * sigma * Eigen::Matrix3d::Identity();
  m.log_likelihood = log_likelihood;
  m.inliers = inliers;
  return m;
}

// Twenty scans at 10 Hz at 1 m/s (t = 0 ... 1.9 s): a settled track whose process acceleration
// has come down from the fallback to its lower bound.
ModeSelector settled(const ModeSelectionOptions& options = {}) {
  ModeSelector selector(options);
  for (int k = 0; k < 20; ++k) {
    const std::vector<Mode> modes{mode(1.0, 0.0, 50)};
    EXPECT_FALSE(selector.update(0.1 * k, modes).refused());
  }
  return selector;
}

TEST(ModeSelection, FirstScanInitialisesOnTheBiggestConsensus) {
  ModeSelector selector;
  const std::vector<Mode> modes{mode(1.0, -5.0, 40), mode(2.5, -1.0, 60)};
  const ModeChoice c = selector.update(0.0, modes);
  EXPECT_EQ(c.decision, ModeDecision::initialised);
  EXPECT_EQ(c.mode, 1);
  EXPECT_DOUBLE_EQ(c.filtered_velocity.x(), 2.5);
}

TEST(ModeSelection, ChoosesTheConsistentModeOverABiggerOne) {
  ModeSelector selector = settled();
  // A mover 1 m/s off the prediction with the bigger consensus, the static scene near 1 m/s.
  const std::vector<Mode> modes{mode(2.0, 10.0, 120), mode(1.02, 0.0, 40)};
  const ModeChoice c = selector.update(2.0, modes);
  EXPECT_EQ(c.decision, ModeDecision::accepted);
  EXPECT_EQ(c.mode, 1);
  EXPECT_NEAR(c.filtered_velocity.x(), 1.0, 0.02);
}

TEST(ModeSelection, AmongConsistentModesTheConsensusDecides) {
  ModeSelector selector = settled();
  const std::vector<Mode> modes{mode(1.01, -3.0, 40), mode(0.99, 2.0, 45)};
  EXPECT_EQ(selector.update(2.0, modes).mode, 1);
}

TEST(ModeSelection, RefusesWhenNoModeIsConsistentAndSaysWhy) {
  ModeSelector selector = settled();
  const std::vector<Mode> modes{mode(2.5, 0.0, 100)};
  const ModeChoice c = selector.update(2.0, modes);
  EXPECT_EQ(c.decision, ModeDecision::refused_no_consistent_mode);
  EXPECT_TRUE(c.refused());
  EXPECT_NE(c.reason.find("gate"), std::string::npos);
  EXPECT_EQ(selector.statistics().refused_no_consistent_mode, 1u);
}

TEST(ModeSelection, RefusesAConsistentModeWithTooFewInliers) {
  ModeSelector selector = settled();
  const std::vector<Mode> modes{mode(1.0, 0.0, 8)};
  const ModeChoice c = selector.update(2.0, modes);
  EXPECT_EQ(c.decision, ModeDecision::refused_few_inliers);
  EXPECT_NE(c.reason.find("8 inliers, expected >= 12"), std::string::npos);
  EXPECT_EQ(selector.statistics().refused_few_inliers, 1u);
}

// A mode far less certain than the prediction (sigma 0.5 against about 0.04 m/s) widens the
// innovation gate until a velocity 1.2 m/s off passes it; weak_mode_gate refuses it, judged
// under the prediction's covariance alone, and still accepts such a mode near the prediction.
TEST(ModeSelection, AWeakModeFarFromAConfidentPredictionIsRefused) {
  const std::vector<Mode> far{mode(2.2, 0.0, 50, 0.5)};
  EXPECT_EQ(settled().update(2.0, far).decision, ModeDecision::accepted);  // the gate alone
  ModeSelectionOptions o;
  o.weak_mode_gate = 2.0;
  ModeSelector selector = settled(o);
  const ModeChoice c = selector.update(2.0, far);
  EXPECT_EQ(c.decision, ModeDecision::refused_weak_mode);
  EXPECT_NE(c.reason.find("less certain than the prediction"), std::string::npos) << c.reason;
  EXPECT_EQ(selector.statistics().refused_weak_mode, 1u);
  EXPECT_NEAR(c.filtered_velocity.x(), 1.0, 1e-9);  // the prediction, untouched
  const std::vector<Mode> near{mode(1.05, 0.0, 50, 0.5)};
  EXPECT_EQ(selector.update(2.1, near).decision, ModeDecision::accepted);
}

// The settled track's process acceleration is at its lower bound, 0.3 m/s^2: the prediction's
// standard deviation is about 0.04 m/s, so a start of 2.5 m/s^2 (0.25 m/s in 0.1 s) lies at
// chi-square ~26, outside the 3-D gate (16.27). Allowing 1.5 m/s^2 in the gate lets it in
// (chi-square ~2.6) but not a mover 1 m/s off the prediction (~41), and changes nothing of the
// filter's own update.
TEST(ModeSelection, TheGateAllowsAStartThatTheFilterNoiseDoesNot) {
  const std::vector<Mode> start{mode(1.25, 0.0, 50)};
  EXPECT_EQ(settled().update(2.0, start).decision, ModeDecision::refused_no_consistent_mode);
  ModeSelectionOptions o;
  o.gate_min_acceleration = 1.5;
  EXPECT_EQ(settled(o).update(2.0, start).decision, ModeDecision::accepted);
  const std::vector<Mode> mover{mode(2.0, 0.0, 50)};
  EXPECT_EQ(settled(o).update(2.0, mover).decision, ModeDecision::refused_no_consistent_mode);
  // Inside both gates, the same update with and without the option.
  const std::vector<Mode> small{mode(1.05, 0.0, 50)};
  const ModeChoice plain = settled().update(2.0, small);
  const ModeChoice allowed = settled(o).update(2.0, small);
  EXPECT_EQ(plain.filtered_velocity, allowed.filtered_velocity);
  EXPECT_EQ(plain.filtered_covariance, allowed.filtered_covariance);
  EXPECT_NE(plain.innovation_chi2, allowed.innovation_chi2);
}

TEST(ModeSelection, RefusalKeepsThePredictionAndGrowsItsCovariance) {
  ModeSelector selector = settled();
  const ModeChoice before = selector.update(2.0, std::vector<Mode>{mode(1.0, 0.0, 50)});
  const ModeChoice refused = selector.update(2.1, std::vector<Mode>{mode(3.0, 0.0, 50)});
  EXPECT_DOUBLE_EQ(refused.filtered_velocity.x(), before.filtered_velocity.x());
  EXPECT_GT(refused.filtered_covariance(0, 0), before.filtered_covariance(0, 0));
}

TEST(ModeSelection, RelocksAfterAgreeingScansAgainstThePrediction) {
  ModeSelectionOptions options;
  options.relock_scans = 3;
  ModeSelector selector = settled(options);
  // The track was wrong: from now on the scene says 2.5 m/s, far outside the gate.
  EXPECT_EQ(selector.update(2.0, std::vector<Mode>{mode(2.5, 0.0, 80)}).decision,
            ModeDecision::refused_no_consistent_mode);
  EXPECT_EQ(selector.update(2.1, std::vector<Mode>{mode(2.51, 0.0, 80)}).decision,
            ModeDecision::refused_no_consistent_mode);
  const ModeChoice third = selector.update(2.2, std::vector<Mode>{mode(2.49, 0.0, 80)});
  EXPECT_EQ(third.decision, ModeDecision::relocked);
  EXPECT_EQ(third.mode, 0);
  EXPECT_DOUBLE_EQ(third.filtered_velocity.x(), 2.49);
  EXPECT_EQ(selector.update(2.3, std::vector<Mode>{mode(2.5, 0.0, 80)}).decision,
            ModeDecision::accepted);
  EXPECT_EQ(selector.statistics().relocked, 1u);
  EXPECT_EQ(selector.statistics().refused_no_consistent_mode, 2u);
}

TEST(ModeSelection, DisagreeingRefusedScansDoNotRelock) {
  ModeSelector selector = settled();
  const double wrong[] = {2.5, -1.0, 3.5, 0.0 - 2.0, 4.5};
  for (int k = 0; k < 5; ++k) {
    const ModeChoice c = selector.update(2.0 + 0.1 * k, std::vector<Mode>{mode(wrong[k], 0.0, 80)});
    EXPECT_EQ(c.decision, ModeDecision::refused_no_consistent_mode) << k;
  }
  EXPECT_EQ(selector.statistics().relocked, 0u);
}

TEST(ModeSelection, AGapReinitialises) {
  ModeSelector selector = settled();
  const ModeChoice c = selector.update(5.0, std::vector<Mode>{mode(3.0, 0.0, 50)});
  EXPECT_EQ(c.decision, ModeDecision::initialised);
  EXPECT_EQ(selector.statistics().initialised, 2u);
}

TEST(ModeSelection, ProcessAccelerationFollowsTheMotionWithinItsBounds) {
  ModeSelectionOptions options;
  options.acceleration_window = 5;
  ModeSelector selector(options);
  EXPECT_DOUBLE_EQ(selector.process_acceleration(), options.max_acceleration);  // the fallback
  // Exactly 1 m/s^2 on vx, noise-free modes: RMS over the axes = 1/sqrt(3).
  for (int k = 0; k <= 5; ++k) {
    selector.update(0.1 * k, std::vector<Mode>{mode(1.0 + 0.1 * k, 0.0, 50, 0.0)});
  }
  EXPECT_NEAR(selector.process_acceleration(), 2.0 / std::sqrt(3.0), 1e-9);
  // Constant velocity: clipped at the lower bound.
  for (int k = 6; k <= 12; ++k)
    selector.update(0.1 * k, std::vector<Mode>{mode(1.6, 0.0, 50, 0.0)});
  EXPECT_DOUBLE_EQ(selector.process_acceleration(), options.min_acceleration);
}

TEST(ModeSelection, StampsMustIncrease) {
  ModeSelector selector = settled();
  EXPECT_THROW(selector.update(0.5, std::vector<Mode>{mode(1.0, 0.0, 50)}), std::invalid_argument);
}

TEST(ModeSelection, ValidationNamesTheField) {
  const auto message = [](ModeSelectionOptions o) {
    try {
      validate(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  ModeSelectionOptions o;
  EXPECT_EQ(message(o), "no error");
  o.max_acceleration = 0.1;
  EXPECT_NE(message(o).find("ModeSelectionOptions::max_acceleration: expected >= min_acceleration"),
            std::string::npos);
  o = {};
  o.dimensions = 4;
  EXPECT_NE(message(o).find("ModeSelectionOptions::dimensions"), std::string::npos);
  o = {};
  o.acceleration_window = 1;
  EXPECT_NE(message(o).find("acceleration_window: expected >= 2, found 1"), std::string::npos);
  EXPECT_THROW(ModeSelector{o}, std::invalid_argument);
  o = {};
  o.weak_mode_gate = -1.0;
  EXPECT_NE(message(o).find("weak_mode_gate: expected a finite number >= 0 (0: off), found -1"),
            std::string::npos);
  o = {};
  o.gate_min_acceleration = NAN;
  EXPECT_NE(message(o).find("gate_min_acceleration: expected a finite number >= 0"),
            std::string::npos);
}

// A simulated track: white acceleration of std a on each axis, one measured mode per scan with
// its true covariance. With the process acceleration pinned to a, the filter is the exact
// Kalman filter of the simulation and its mean NEES must be near the degrees of freedom.
TEST(ModeSelection, FilteredCovarianceShrinksAndStaysConsistent) {
  const double a = 0.3, dt = 0.1, sigma = 0.05;
  ModeSelectionOptions options;
  options.min_acceleration = options.max_acceleration = a;
  options.gate_chi2 = 1e6;  // a 99.9 % gate would refuse a couple of these 2000 honest scans
  ModeSelector selector(options);
  sdk::SplitMix64 rng(42);
  Eigen::Vector3d truth(1.0, 0.2, 0.0);
  double nees = 0.0;
  int counted = 0;
  double first_variance = 0.0, last_variance = 0.0;
  for (int k = 0; k < 2000; ++k) {
    if (k > 0) {
      for (int i = 0; i < 3; ++i) truth(i) += a * dt * rng.normal();
    }
    Mode m = mode(0.0, 0.0, 50, sigma);
    for (int i = 0; i < 3; ++i) m.velocity(i) = truth(i) + sigma * rng.normal();
    const ModeChoice c = selector.update(dt * k, std::vector<Mode>{m});
    ASSERT_FALSE(c.refused()) << k;
    if (k == 0) first_variance = c.filtered_covariance(0, 0);
    last_variance = c.filtered_covariance(0, 0);
    if (k >= 20) {
      const Eigen::Vector3d e = c.filtered_velocity - truth;
      nees += e.dot(c.filtered_covariance.inverse() * e);
      ++counted;
    }
  }
  EXPECT_LT(last_variance, 0.8 * first_variance);
  const double mean_nees = nees / counted;
  EXPECT_GT(mean_nees, 0.7 * 3);
  EXPECT_LT(mean_nees, 1.5 * 3);
}

// --- On the hard scenarios, with modes searched here (msac_modes.hpp) -----------------------

struct Outcome {
  uint32_t scans = 0, captured_single = 0, captured_selected = 0, refused = 0;
  double oracle_sq = 0, selected_sq = 0, filtered_sq = 0, filtered_nees = 0;  // over accepted scans
  uint32_t accepted = 0;
};

// A scan is captured when its error exceeds 0.3 m/s and 5x the oracle's (as rave eval scores).
Outcome run_scenario(const std::string& name, double sigma_d, double sigma_theta_deg) {
  const io::SyntheticSequence sequence = io::parse_synthetic_spec("synthetic:" + name);
  ModeSelector selector;
  Outcome out;
  const auto captured = [](const Eigen::Vector3d& v, const Eigen::Vector3d& truth,
                           const Eigen::Vector3d& oracle) {
    const double e = (v - truth).norm();
    return e > 0.3 && e > 5.0 * (oracle - truth).norm();
  };
  for (uint32_t k = 0; k < io::synthetic_scan_count(sequence); ++k) {
    double stamp = 0.0;
    const synthetic::LabeledScan labeled = io::synthetic_sequence_scan(sequence, k, stamp);
    const ScanEstimate oracle = oracle_estimate(labeled.scan);
    const std::vector<Mode> modes =
        test::msac_modes(labeled.scan, sigma_d, sigma_theta_deg * 0.01745, k);
    if (modes.empty() || oracle.status != EstimateStatus::ok) continue;
    ++out.scans;
    out.captured_single += captured(modes[0].velocity, labeled.velocity, oracle.velocity);
    const ModeChoice c = selector.update(stamp, modes);
    if (c.refused()) {
      ++out.refused;
      continue;
    }
    const Eigen::Vector3d& chosen = modes[static_cast<std::size_t>(c.mode)].velocity;
    out.captured_selected += captured(chosen, labeled.velocity, oracle.velocity);
    if (k < 10) continue;  // the filter's start
    const Eigen::Vector3d filtered_error = c.filtered_velocity - labeled.velocity;
    ++out.accepted;
    out.oracle_sq += (oracle.velocity - labeled.velocity).squaredNorm();
    out.selected_sq += (chosen - labeled.velocity).squaredNorm();
    out.filtered_sq += filtered_error.squaredNorm();
    out.filtered_nees += filtered_error.dot(c.filtered_covariance.inverse() * filtered_error);
  }
  return out;
}

// The biggest consensus is captured on a few scans of each scenario; choosing among the modes
// with the tracker removes (nearly) all of them, at a coverage cost of a few refused scans, and
// its filtered estimate is near the per-scan oracle with an honest covariance. (The modes come
// from a small MSAC search written here, with the scenario's noise known, so that the selector is
// tested apart from any rejector; tests/accuracy/hard_scenarios_test.cpp runs the whole pipeline,
// the ransac plugin's modes included.)
TEST(ModeSelectionOnHardScenarios, FewerCapturedScansThanTheBiggestConsensus) {
  struct Case {
    const char* name;
    double sigma_d, sigma_theta_deg;
  };
  for (const Case& c : {Case{"hard_handheld_3d", 0.03, 2.5}, Case{"hard_crowd_3d", 0.05, 2.25}}) {
    const Outcome o = run_scenario(c.name, c.sigma_d, c.sigma_theta_deg);
    std::printf(
        "%s: %u scans, biggest consensus captured on %u, selector on %u (refused %u); "
        "RMSE |e| / oracle: selected %.2f, filtered %.2f; filtered NEES %.2f (dof 3)\n",
        c.name, o.scans, o.captured_single, o.captured_selected, o.refused,
        std::sqrt(o.selected_sq / o.oracle_sq), std::sqrt(o.filtered_sq / o.oracle_sq),
        o.filtered_nees / o.accepted);
    EXPECT_GE(o.captured_single, 3u) << c.name;
    EXPECT_LE(o.captured_selected, 1u) << c.name;
    EXPECT_LE(o.refused, o.scans / 50) << c.name;
    EXPECT_LT(std::sqrt(o.selected_sq / o.oracle_sq), 1.2) << c.name;
    EXPECT_LT(std::sqrt(o.filtered_sq / o.oracle_sq), 1.1) << c.name;
    EXPECT_GT(o.filtered_nees / o.accepted, 0.7 * 3) << c.name;
    EXPECT_LT(o.filtered_nees / o.accepted, 1.5 * 3) << c.name;
  }
}

}  // namespace
}  // namespace rave
