// The downhill simplex of the noise identification (core/src/motion/nelder_mead.hpp).
#include "nelder_mead.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace rave::motion::detail {
namespace {

// The search's options without bounds (designated initializers that leave out the bounds would
// draw -Wmissing-field-initializers).
SimplexOptions unbounded(double step, int max_evaluations, double x_tolerance, double f_tolerance) {
  SimplexOptions options;
  options.step = step;
  options.max_evaluations = max_evaluations;
  options.x_tolerance = x_tolerance;
  options.f_tolerance = f_tolerance;
  return options;
}

// Rosenbrock's valley from its classic start (-1.2, 1): a curved, badly scaled minimum at
// (1, 1) that a simplex reaches in a few hundred evaluations.
TEST(NelderMead, FindsRosenbrocksMinimum) {
  const auto rosenbrock = [](const Eigen::VectorXd& x) {
    return 100.0 * std::pow(x(1) - x(0) * x(0), 2) + std::pow(1.0 - x(0), 2);
  };
  const SimplexMinimum m =
      minimize_simplex(rosenbrock, Eigen::Vector2d(-1.2, 1.0), unbounded(0.5, 1000, 1e-6, 1e-12));
  EXPECT_TRUE(m.converged);
  EXPECT_NEAR(m.x(0), 1.0, 1e-4);
  EXPECT_NEAR(m.x(1), 1.0, 1e-4);
  EXPECT_LT(m.value, 1e-8);
  EXPECT_LT(m.evaluations, 1000);
}

// A quadratic in four unknowns (the identification's count), each scaled differently.
TEST(NelderMead, FindsTheMinimumOfAScaledQuadraticInFourUnknowns) {
  const Eigen::Vector4d centre(0.7, -2.0, 1.5, -0.3), weight(1.0, 10.0, 0.1, 3.0);
  const auto f = [&](const Eigen::VectorXd& x) {
    return (weight.array() * (x - centre).array().square()).sum();
  };
  const SimplexMinimum m =
      minimize_simplex(f, Eigen::Vector4d::Zero(), unbounded(0.7, 2000, 1e-5, 1e-10));
  EXPECT_TRUE(m.converged);
  EXPECT_LT((m.x - centre).cwiseAbs().maxCoeff(), 1e-3);
}

// Where f cannot be evaluated (NaN) the simplex keeps away: the minimum of x^2 on x >= 0.5,
// NaN below, is found at the boundary's side.
TEST(NelderMead, NeverKeepsAPointWhereTheFunctionIsNotANumber) {
  int nan_points = 0;
  const auto f = [&](const Eigen::VectorXd& x) {
    if (x(0) < 0.5) {
      ++nan_points;
      return std::numeric_limits<double>::quiet_NaN();
    }
    return x(0) * x(0);
  };
  const SimplexMinimum m = minimize_simplex(f, Eigen::VectorXd::Constant(1, 3.0));
  EXPECT_GT(nan_points, 0);
  EXPECT_GE(m.x(0), 0.5);
  EXPECT_NEAR(m.x(0), 0.5, 1e-2);
  EXPECT_TRUE(std::isfinite(m.value));
}

// A minimum beyond a bound is found on the bound, and the search converges there instead of
// wandering where f would be flat if it were clamped (what the noise identification's floor does
// on radarscenes_108); a first step that would leave the box goes the other way.
TEST(NelderMead, StopsOnABoundThatHoldsTheMinimumBack) {
  const auto f = [](const Eigen::VectorXd& x) {
    return std::pow(x(0) + 3.0, 2) + std::pow(x(1) - 0.5, 2);
  };
  SimplexOptions options = unbounded(0.7, SimplexOptions{}.max_evaluations, 1e-4, 1e-8);
  options.lower = Eigen::Vector2d(-1.0, -1.0);
  options.upper = Eigen::Vector2d(1.0, 0.8);
  int outside = 0;
  const auto counted = [&](const Eigen::VectorXd& x) {
    outside +=
        (x.array() < options.lower.array()).any() || (x.array() > options.upper.array()).any();
    return f(x);
  };
  const SimplexMinimum m = minimize_simplex(counted, Eigen::Vector2d(0.5, 0.5), options);
  EXPECT_TRUE(m.converged);
  EXPECT_EQ(outside, 0);
  EXPECT_DOUBLE_EQ(m.x(0), -1.0);
  EXPECT_NEAR(m.x(1), 0.5, 1e-3);
}

// The evaluation budget is kept: it stops without converging.
TEST(NelderMead, StopsAtItsEvaluationBudget) {
  const auto f = [](const Eigen::VectorXd& x) { return x.squaredNorm(); };
  const SimplexMinimum m = minimize_simplex(
      f, Eigen::Vector3d(5, 5, 5),
      unbounded(0.1, 12, SimplexOptions{}.x_tolerance, SimplexOptions{}.f_tolerance));
  EXPECT_FALSE(m.converged);
  EXPECT_LE(m.evaluations, 12 + 3);  // a shrink evaluates every vertex but the best
  EXPECT_LT(m.value, 75.0);
}

}  // namespace
}  // namespace rave::motion::detail
