// What the robust losses buy without an outlier rejector, and what they cost: on scans with 30 %
// random outliers Cauchy and Huber beat L2 by far, but the Cauchy loss is non-convex, so it
// needs a good start (the previous scan's estimate) and fails from a bad one.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "rave/sdk/random.hpp"
#include "rave/synthetic.hpp"
#include "solver_harness.hpp"

namespace {

using rave::test::Config;
using rave::test::SolverPlugin;

rave::synthetic::LabeledScan outlier_scan(uint64_t seed) {
  rave::synthetic::ScanSpec spec;
  spec.detections = 200;
  spec.outlier_fraction = 0.3;
  spec.seed = seed;
  return rave::synthetic::make_scan(spec);
}

Config loss(const char* name) { return {{"loss", std::string(name)}, {"loss_scale", 0.15}}; }

// RMSE of |v - truth| over 20 fixed seeds. No rejector, no knowledge of the truth: the robust
// fits start from the plain LS solution of the same scan (outliers included).
TEST(RobustLoss, CauchyAndHuberBeatL2ByFiveTimesOnThirtyPercentOutliers) {
  SolverPlugin bfgs("bfgs", "bfgs");
  SolverPlugin ls("ls", "ls");
  double sum_l2 = 0, sum_cauchy = 0, sum_huber = 0;
  const int seeds = 20;
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto data = outlier_scan(static_cast<uint64_t>(100 + seed));
    const auto start = ls.solve({}, data.scan, 3, Eigen::Vector3d::Zero());
    ASSERT_EQ(start.status, RAVE_STATUS_OK) << start.error;
    const auto l2 = bfgs.solve(loss("l2"), data.scan, 3, start.velocity);
    const auto cauchy = bfgs.solve(loss("cauchy"), data.scan, 3, start.velocity);
    const auto huber = bfgs.solve(loss("huber"), data.scan, 3, start.velocity);
    ASSERT_EQ(cauchy.status, RAVE_STATUS_OK) << cauchy.error;
    ASSERT_EQ(huber.status, RAVE_STATUS_OK) << huber.error;
    sum_l2 += (l2.velocity - data.velocity).squaredNorm();
    sum_cauchy += (cauchy.velocity - data.velocity).squaredNorm();
    sum_huber += (huber.velocity - data.velocity).squaredNorm();
  }
  const double rmse_l2 = std::sqrt(sum_l2 / seeds), rmse_cauchy = std::sqrt(sum_cauchy / seeds),
               rmse_huber = std::sqrt(sum_huber / seeds);
  std::cout << "[rmse] l2 " << rmse_l2 << " cauchy " << rmse_cauchy << " huber " << rmse_huber
            << " m/s; ratios l2/cauchy " << rmse_l2 / rmse_cauchy << ", l2/huber "
            << rmse_l2 / rmse_huber << "\n";
  EXPECT_GE(rmse_l2 / rmse_cauchy, 5.0);
  EXPECT_GE(rmse_l2 / rmse_huber, 5.0);
}

// The Cauchy loss has more than one minimum. With random-Doppler outliers we found no start
// that fails (160 starts 3 to 20 m/s from the truth all reached it), so the demonstration uses
// the realistic hard case: 30 % of the detections on one moving object. From the previous
// scan's estimate (truth plus a small perturbation) BFGS finds the radar's velocity; from a
// start far away it converges (zero gradient, CONVERGED) to a wrong local minimum with a
// higher cost.
TEST(RobustLoss, CauchyNeedsAGoodStartAndFailsFromABadOne) {
  SolverPlugin bfgs("bfgs", "bfgs");
  rave::synthetic::ScanSpec spec;
  spec.detections = 200;
  spec.outlier_fraction = 0.3;
  spec.outlier_model = rave::synthetic::OutlierModel::coherent_mover;
  spec.seed = 201;
  const auto data = rave::synthetic::make_scan(spec);
  const Eigen::Vector3d previous_scan = data.velocity + Eigen::Vector3d(0.2, -0.15, 0.1);
  const auto good = bfgs.solve(loss("cauchy"), data.scan, 3, previous_scan);
  ASSERT_EQ(good.status, RAVE_STATUS_OK) << good.error;
  EXPECT_LT((good.velocity - data.velocity).norm(), 0.05);
  EXPECT_EQ(good.stats.termination, RAVE_TERMINATION_CONVERGED);

  // Plain BFGS (H0 = identity) walks downhill into the minimum of the basin it starts in. The
  // default H0, the loss's Hessian or IRLS matrix at the start, makes the first step an IRLS
  // step, which from this start happens to jump into the right basin; the wrong minimum is still
  // there, and only the plain iteration shows it reliably.
  Config plain = loss("cauchy");
  plain.push_back({"initial_hessian", std::string("identity")});
  const Eigen::Vector3d far_away(6.3, -9.1, 0.8);
  const auto bad = bfgs.solve(plain, data.scan, 3, far_away);
  ASSERT_EQ(bad.status, RAVE_STATUS_OK) << bad.error;
  std::cout << "[local-minimum] good " << good.velocity.transpose() << " cost "
            << good.stats.final_cost << "; from far " << bad.velocity.transpose() << " cost "
            << bad.stats.final_cost << " (" << bad.stats.iterations << " iterations)\n";
  EXPECT_EQ(bad.stats.termination, RAVE_TERMINATION_CONVERGED);
  EXPECT_GT((bad.velocity - data.velocity).norm(), 1.0);          // a wrong answer...
  EXPECT_GT(bad.stats.final_cost, good.stats.final_cost * 1.05);  // ...at a worse minimum
  // It is a genuine minimum, not an early stop: a fresh start next to it returns to it.
  const auto again =
      bfgs.solve(plain, data.scan, 3, bad.velocity + Eigen::Vector3d(0.01, -0.01, 0.01));
  EXPECT_LT((again.velocity - bad.velocity).norm(), 1e-4);
}

}  // namespace
