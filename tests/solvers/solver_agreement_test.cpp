// bfgs, ceres (LM and line-search BFGS) and nlopt (LD_LBFGS) minimise the same objective of
// rave/sdk/losses.hpp: on the same problem, from the same start, they must reach the same
// velocity (1e-6 m/s) and the same cost (1e-9 relative), for every loss.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>

#include "rave/synthetic.hpp"
#include "solver_harness.hpp"

namespace {

using rave::test::Config;
using rave::test::scan_of;
using rave::test::SolverPlugin;

struct LossCase {
  const char* name;
  const char* loss;
  double alpha;         // only read for "barron"
  double scale = 0.15;  // c [m/s]: 3 sigma of the synthetic Doppler noise
};

// Every loss, and Barron's general loss at shapes between and beyond the named cases.
const LossCase kLossCases[] = {
    {"l2", "l2", 1.0},
    // Truncated L2 is piecewise quadratic with a local minimum for every consistent inlier set:
    // at c = 3 sigma some inliers sit at the threshold and solvers that are each right stop in
    // neighbouring pieces (measured: 5e-3 m/s apart). At c = 10 sigma no inlier is near it.
    {"truncated_l2", "truncated_l2", 1.0, 0.5},
    {"cauchy", "cauchy", 1.0},
    {"huber", "huber", 1.0},
    {"geman_mcclure", "geman_mcclure", 1.0},
    {"welsch", "welsch", 1.0},
    {"l1_l2", "l1_l2", 1.0},
    {"charbonnier", "charbonnier", 1.0},
    {"barron_alpha_1.5", "barron", 1.5},
    {"barron_alpha_0", "barron", 0.0},
    {"barron_alpha_0.5", "barron", 0.5},
    {"barron_alpha_-1", "barron", -1.0},
    {"barron_alpha_-inf", "barron", -std::numeric_limits<double>::infinity()},
};

Config loss_config(const LossCase& c) {
  return {{"loss", std::string(c.loss)}, {"loss_scale", c.scale}, {"barron_alpha", c.alpha}};
}

Config with(Config base, const Config& extra) {
  base.insert(base.end(), extra.begin(), extra.end());
  return base;
}

// Tolerances tight enough that each solver's own stopping error is far below the agreement
// asked for.
const Config kBfgsTight = {{"gradient_tolerance", 1e-13},
                           {"function_tolerance", 0.0},
                           {"parameter_tolerance", 1e-15},
                           {"max_iterations", int64_t{1000}}};
const Config kCeresTight = {{"gradient_tolerance", 1e-15},
                            {"function_tolerance", 1e-16},
                            {"parameter_tolerance", 1e-15},
                            {"max_iterations", int64_t{1000}}};
const Config kNloptTight = {{"function_tolerance", 1e-16},
                            {"parameter_tolerance", 1e-14},
                            {"max_evaluations", int64_t{20000}}};

class SolverAgreement : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    bfgs_ = std::make_unique<SolverPlugin>("bfgs", "bfgs");
    ceres_ = std::make_unique<SolverPlugin>("ceres", "ceres");
    nlopt_ = std::make_unique<SolverPlugin>("nlopt", "nlopt");
  }
  static void TearDownTestSuite() {
    bfgs_.reset();
    ceres_.reset();
    nlopt_.reset();
  }

  // Runs the four solvers on `data` for every loss, from truth + a small offset (a good start,
  // so that the non-convex losses have one basin to find), and checks the agreement.
  static void expect_agreement(const rave::synthetic::LabeledScan& data, int dims,
                               const char* problem, const Config& extra = {}) {
    const Eigen::Vector3d start =
        data.velocity + Eigen::Vector3d(0.04, -0.03, dims == 3 ? 0.02 : 0.0);
    for (const LossCase& c : kLossCases) {
      const Config loss = with(loss_config(c), extra);
      struct Run {
        const char* solver;
        rave::test::SolveOutcome out;
      };
      const Run runs[] = {
          {"bfgs", bfgs_->solve(with(loss, kBfgsTight), data.scan, dims, start)},
          {"ceres_lm", ceres_->solve(with(loss, kCeresTight), data.scan, dims, start)},
          {"ceres_line_search",
           ceres_->solve(with(with(loss, kCeresTight), {{"minimizer", std::string("line_search")}}),
                         data.scan, dims, start)},
          {"nlopt_lbfgs", nlopt_->solve(with(loss, kNloptTight), data.scan, dims, start)},
      };
      double max_velocity = 0.0, max_cost = 0.0;
      for (const Run& r : runs) {
        ASSERT_EQ(r.out.status, RAVE_STATUS_OK) << r.solver << " " << c.name << ": " << r.out.error;
        const double dv = (r.out.velocity - runs[0].out.velocity).lpNorm<Eigen::Infinity>();
        const double dc = std::abs(r.out.stats.final_cost - runs[0].out.stats.final_cost) /
                          std::max(std::abs(runs[0].out.stats.final_cost), 1e-300);
        EXPECT_LE(dv, 1e-6) << r.solver << " vs bfgs, " << problem << ", " << c.name;
        EXPECT_LE(dc, 1e-9) << r.solver << " vs bfgs, " << problem << ", " << c.name;
        if (dims == 2) {
          EXPECT_EQ(r.out.velocity.z(), 0.0);
        }
        max_velocity = std::max(max_velocity, dv);
        max_cost = std::max(max_cost, dc);
      }
      // The same solution gives the same covariance (one shared function).
      for (const Run& r : runs) {
        const Eigen::Matrix2d a = r.out.covariance.topLeftCorner<2, 2>();
        const Eigen::Matrix2d b = runs[0].out.covariance.topLeftCorner<2, 2>();
        EXPECT_LE((a - b).norm(), 1e-6 * b.norm()) << r.solver << " " << c.name;
      }
      std::cout << "[agreement] " << problem << " " << c.name << ": max |dv| = " << max_velocity
                << " m/s, max relative cost diff = " << max_cost << "\n";
    }
  }

  static inline std::unique_ptr<SolverPlugin> bfgs_, ceres_, nlopt_;
};

TEST_F(SolverAgreement, CleanThreeDimensionalScan) {
  expect_agreement(scan_of(3, 0.05, 0.0, 31), 3, "clean-3d");
}

TEST_F(SolverAgreement, ThreeDimensionalScanWithThirtyPercentOutliers) {
  expect_agreement(scan_of(3, 0.05, 0.3, 32), 3, "outliers-3d");
}

TEST_F(SolverAgreement, TwoDimensionalScanWithThirtyPercentOutliers) {
  expect_agreement(scan_of(2, 0.05, 0.3, 33), 2, "outliers-2d");
}

TEST_F(SolverAgreement, SnrWeightedThreeDimensionalScanWithOutliers) {
  expect_agreement(scan_of(3, 0.05, 0.3, 34), 3, "outliers-3d-snr",
                   {{"weights", std::string("snr")}});
}

}  // namespace
