// Tests of the BFGS minimiser and its strong-Wolfe line search (plugins/bfgs/bfgs_minimizer.hpp).
#include "plugins/bfgs/bfgs_minimizer.hpp"

#include <gtest/gtest.h>

namespace {

using rave::bfgs::Objective;

// Rosenbrock's function, the classic curved valley (N&W eq. 2.22), minimum 0 at (1, 1).
double rosenbrock(const Eigen::VectorXd& x, Eigen::VectorXd& g) {
  const double a = x(1) - x(0) * x(0), b = 1.0 - x(0);
  g.resize(2);
  g(0) = -400.0 * x(0) * a - 2.0 * b;
  g(1) = 200.0 * a;
  return 100.0 * a * a + b * b;
}

TEST(BfgsMinimizer, SolvesRosenbrockFromTheClassicStart) {
  rave::bfgs::BfgsOptions options;
  options.gradient_tolerance = 1e-10;
  const auto summary = rave::bfgs::minimize_bfgs(&rosenbrock, Eigen::Vector2d(-1.2, 1.0), options);
  EXPECT_EQ(summary.stop, rave::bfgs::BfgsStop::gradient);
  EXPECT_NEAR(summary.x(0), 1.0, 1e-8);
  EXPECT_NEAR(summary.x(1), 1.0, 1e-8);
  EXPECT_LT(summary.iterations, 60);  // superlinear: N&W report ~35 iterations
}

TEST(BfgsMinimizer, LineSearchStepSatisfiesTheStrongWolfeConditions) {
  const Objective f = &rosenbrock;
  const rave::bfgs::LineSearchOptions options;
  for (const Eigen::Vector2d& x :
       {Eigen::Vector2d(-1.2, 1.0), Eigen::Vector2d(0.5, -0.3), Eigen::Vector2d(2.0, 2.0)}) {
    rave::bfgs::LineSearchPoint start;
    start.gradient.resize(2);
    start.value = f(x, start.gradient);
    const Eigen::VectorXd direction = -start.gradient;
    start.slope = direction.dot(start.gradient);
    // A first step far too long (1) and one far too short (1e-6) must both end in a Wolfe step.
    for (double first : {1.0, 1e-6}) {
      rave::bfgs::LineSearchPoint accepted;
      int evaluations = 0;
      ASSERT_TRUE(rave::bfgs::strong_wolfe_line_search(f, x, direction, start, first, options,
                                                       accepted, evaluations))
          << x.transpose() << " first " << first;
      EXPECT_LE(accepted.value,
                start.value + options.sufficient_decrease * accepted.step * start.slope);
      EXPECT_LE(std::abs(accepted.slope), -options.curvature * start.slope);
      EXPECT_LT(evaluations, options.max_evaluations);
    }
  }
}

TEST(BfgsMinimizer, CubicInterpolationFindsTheMinimumOfACubic) {
  // phi(a) = (a - 0.3)^2 (a + 1): its local minimum on [0, 1] is at 0.3, and a cubic is
  // interpolated exactly.
  auto point = [](double a) {
    rave::bfgs::LineSearchPoint p;
    p.step = a;
    p.value = (a - 0.3) * (a - 0.3) * (a + 1.0);
    p.slope = 2.0 * (a - 0.3) * (a + 1.0) + (a - 0.3) * (a - 0.3);
    return p;
  };
  EXPECT_NEAR(rave::bfgs::interpolate_step(point(0.0), point(1.0)), 0.3, 1e-12);
  EXPECT_NEAR(rave::bfgs::interpolate_step(point(1.0), point(0.0)), 0.3, 1e-12);
  // Outside the safeguarded inner bracket: bisection.
  EXPECT_DOUBLE_EQ(rave::bfgs::interpolate_step(point(0.28), point(2.0)), 1.14);
}

}  // namespace
