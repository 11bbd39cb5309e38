// The Ceres loss of each rave loss is exactly 2 f(s) (Ceres minimises (1/2) sum rho_ceres), with
// derivatives to match, including the ones mapped onto Ceres' own loss classes.
#include "plugins/ceres/ceres_losses.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace {

using rave::sdk::LossKind;
using rave::sdk::LossSpec;

TEST(CeresLosses, EveryMappingIsTwiceTheRaveLoss) {
  const LossSpec specs[] = {{LossKind::l2, 0.2, 1.0},
                            {LossKind::truncated_l2, 0.2, 1.0},
                            {LossKind::cauchy, 0.2, 1.0},
                            {LossKind::huber, 0.2, 1.0},
                            {LossKind::geman_mcclure, 0.2, 1.0},
                            {LossKind::welsch, 0.2, 1.0},
                            {LossKind::l1_l2, 0.2, 1.0},
                            {LossKind::charbonnier, 0.2, 1.0},
                            {LossKind::barron, 0.2, 0.0},
                            {LossKind::barron, 0.2, 1.0},
                            {LossKind::barron, 0.2, 2.0},
                            {LossKind::barron, 0.2, -3.0},
                            {LossKind::barron, 0.2, -std::numeric_limits<double>::infinity()}};
  for (const LossSpec& spec : specs) {
    const auto ceres_loss = rave::ceres_solver::make_ceres_loss(spec);
    for (double s : {0.0, 1e-6, 0.01, 0.04, 0.09, 1.0, 30.0}) {
      double rho[3] = {s, 1.0, 0.0};  // Ceres' trivial loss when the mapping is nullptr
      if (ceres_loss) ceres_loss->Evaluate(s, rho);
      const auto d = spec.evaluate_squared(s);
      const double tol = 1e-13;
      EXPECT_NEAR(rho[0], 2.0 * d.value, tol * std::max(1.0, rho[0]))
          << loss_name(spec.kind) << " " << spec.alpha << " s=" << s;
      EXPECT_NEAR(rho[1], 2.0 * d.first, tol)
          << loss_name(spec.kind) << " " << spec.alpha << " s=" << s;
      if (s > 0.0) {
        EXPECT_NEAR(rho[2], 2.0 * d.second, 1e-10 * std::max(1.0, std::abs(rho[2])))
            << loss_name(spec.kind) << " " << spec.alpha << " s=" << s;
      }
    }
  }
}

// The named Ceres classes are used where they are exact (not the generic fallback).
TEST(CeresLosses, NativeCeresLossesAreUsedWhereTheyExist) {
  EXPECT_EQ(rave::ceres_solver::make_ceres_loss({LossKind::l2, 0.2, 1.0}), nullptr);
  EXPECT_NE(dynamic_cast<ceres::HuberLoss*>(
                rave::ceres_solver::make_ceres_loss({LossKind::huber, 0.2, 1.0}).get()),
            nullptr);
  EXPECT_NE(dynamic_cast<ceres::CauchyLoss*>(
                rave::ceres_solver::make_ceres_loss({LossKind::cauchy, 0.2, 1.0}).get()),
            nullptr);
  EXPECT_NE(dynamic_cast<ceres::SoftLOneLoss*>(
                rave::ceres_solver::make_ceres_loss({LossKind::charbonnier, 0.2, 1.0}).get()),
            nullptr);
  EXPECT_NE(dynamic_cast<rave::ceres_solver::LossSpecLoss*>(
                rave::ceres_solver::make_ceres_loss({LossKind::welsch, 0.2, 1.0}).get()),
            nullptr);
}

}  // namespace
