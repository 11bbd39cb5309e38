// bfgs_minimizer.hpp - dense BFGS with a strong-Wolfe line search, for the small (2- or
// 3-variable) problems of the bfgs solver plugin. Independent of radar: a function of x.
//
// Nocedal & Wright, "Numerical Optimization", 2nd ed., 2006:
//  - BFGS inverse-Hessian update, eq. 6.17, starting from the caller's H0 when it has one (sec.
//    6.1: "the inverse of an approximate Hessian" at x0), else from the identity rescaled by
//    eq. 6.20 before the first update; the update is skipped when the curvature y^T s is not
//    positive (it cannot be with a strong-Wolfe step on a smooth function, but the losses with
//    a kink, Huber and truncated L2, are only piecewise smooth);
//  - line search, Algorithm 3.5, with zoom, Algorithm 3.6; the trial step inside zoom is the
//    minimiser of the cubic through both ends (eq. 3.59), safeguarded to the inner 80 % of the
//    bracket, else bisection.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>

namespace rave::bfgs {

struct LineSearchOptions {
  double sufficient_decrease = 1e-4;  // c1 of the Wolfe conditions (N&W eq. 3.7a)
  double curvature = 0.9;             // c2 (N&W eq. 3.7b, strong form); c1 < c2 < 1
  double max_step = 1e10;             // alpha_max of Algorithm 3.5
  int max_evaluations = 60;           // over bracketing and zoom together
};

struct BfgsOptions {
  int max_iterations = 200;
  double gradient_tolerance = 1e-10;   // stop when |grad F|_inf <= this
  double function_tolerance = 1e-14;   // stop when |F_k - F_k+1| <= this * max(|F_k|, 1e-300)
  double parameter_tolerance = 1e-12;  // stop when |step|_inf <= this * (|x|_inf + this)
  LineSearchOptions line_search;
};

enum class BfgsStop { gradient, function, parameter, max_iterations, line_search_failed };

struct BfgsSummary {
  Eigen::VectorXd x;
  double cost = 0.0;
  Eigen::VectorXd gradient;
  int iterations = 0;
  int evaluations = 0;
  BfgsStop stop = BfgsStop::max_iterations;
};

// F(x) and writes grad F(x) into the second argument.
using Objective = std::function<double(const Eigen::VectorXd&, Eigen::VectorXd&)>;

struct LineSearchPoint {
  double step = 0.0, value = 0.0, slope = 0.0;  // alpha, phi(alpha), phi'(alpha)
  Eigen::VectorXd gradient;
};

// Minimiser of the cubic interpolating phi and phi' at a and b (N&W eq. 3.59), or bisection
// when the cubic has no minimiser safely inside the bracket.
inline double interpolate_step(const LineSearchPoint& a, const LineSearchPoint& b) {
  const double lo = std::min(a.step, b.step), hi = std::max(a.step, b.step);
  const double bisection = 0.5 * (lo + hi);
  const double d1 = a.slope + b.slope - 3.0 * (a.value - b.value) / (a.step - b.step);
  const double discriminant = d1 * d1 - a.slope * b.slope;
  if (!(discriminant >= 0.0)) return bisection;
  const double d2 = std::copysign(std::sqrt(discriminant), b.step - a.step);
  const double denominator = b.slope - a.slope + 2.0 * d2;
  if (denominator == 0.0) return bisection;
  const double trial = b.step - (b.step - a.step) * (b.slope + d2 - d1) / denominator;
  const double margin = 0.1 * (hi - lo);
  if (!std::isfinite(trial) || trial < lo + margin || trial > hi - margin) return bisection;
  return trial;
}

// Strong-Wolfe line search along `direction` from x (N&W Algorithms 3.5 and 3.6). Returns false
// when no step satisfying both conditions was found within the evaluation budget; `accepted`
// then holds the best point with sufficient decrease, if any (step > 0), else step = 0.
inline bool strong_wolfe_line_search(const Objective& f, const Eigen::VectorXd& x,
                                     const Eigen::VectorXd& direction, const LineSearchPoint& start,
                                     double first_step, const LineSearchOptions& o,
                                     LineSearchPoint& accepted, int& evaluations) {
  const double c1 = o.sufficient_decrease, c2 = o.curvature;
  auto evaluate = [&](double step) {
    LineSearchPoint p;
    p.step = step;
    p.gradient.resize(x.size());
    p.value = f(x + step * direction, p.gradient);
    p.slope = p.gradient.dot(direction);
    ++evaluations;
    return p;
  };
  auto sufficient = [&](const LineSearchPoint& p) {
    return p.value <= start.value + c1 * p.step * start.slope;
  };
  auto curvature_met = [&](const LineSearchPoint& p) {
    return std::abs(p.slope) <= -c2 * start.slope;
  };
  accepted = start;
  int budget = o.max_evaluations;

  // Algorithm 3.6: lo has sufficient decrease and the lowest value so far; the bracket [lo, hi]
  // contains a strong-Wolfe step.
  auto zoom = [&](LineSearchPoint lo, LineSearchPoint hi) {
    while (budget-- > 0) {
      if (std::abs(hi.step - lo.step) <= 1e-16 * std::max(1.0, lo.step)) break;
      const LineSearchPoint trial = evaluate(interpolate_step(lo, hi));
      if (!std::isfinite(trial.value) || !sufficient(trial) || trial.value >= lo.value) {
        hi = trial;
      } else {
        if (curvature_met(trial)) {
          accepted = trial;
          return true;
        }
        if (trial.slope * (hi.step - lo.step) >= 0.0) hi = lo;
        lo = trial;
      }
    }
    if (lo.step > 0.0) accepted = lo;  // sufficient decrease, curvature not met
    return false;
  };

  // Algorithm 3.5: grow the step until a bracket is found or the conditions hold.
  LineSearchPoint previous = start;
  double step = first_step;
  for (int i = 1; budget-- > 0; ++i) {
    const LineSearchPoint current = evaluate(step);
    if (!std::isfinite(current.value) || !sufficient(current) ||
        (i > 1 && current.value >= previous.value)) {
      return zoom(previous, current);
    }
    if (curvature_met(current)) {
      accepted = current;
      return true;
    }
    if (current.slope >= 0.0) return zoom(current, previous);
    previous = current;
    if (step >= o.max_step) break;
    step = std::min(2.0 * step, o.max_step);
  }
  if (previous.step > 0.0) accepted = previous;
  return false;
}

// `initial_inverse_hessian` (n x n, symmetric positive definite), when given, is H0: with the
// inverse of the true Hessian at x the first step is Newton's and the iteration is superlinear
// from the start; without it H0 is the identity, rescaled after the first step (eq. 6.20).
inline BfgsSummary minimize_bfgs(const Objective& f, Eigen::VectorXd x, const BfgsOptions& o,
                                 const Eigen::MatrixXd* initial_inverse_hessian = nullptr) {
  const Eigen::Index n = x.size();
  BfgsSummary summary;
  Eigen::VectorXd gradient(n);
  double cost = f(x, gradient);
  summary.evaluations = 1;
  Eigen::MatrixXd inverse_hessian = Eigen::MatrixXd::Identity(n, n);
  bool scaled = false;  // H has the problem's units: steps of length 1 are the natural guess
  if (initial_inverse_hessian != nullptr) {
    inverse_hessian = *initial_inverse_hessian;
    scaled = true;
  }
  auto finish = [&](BfgsStop stop) {
    summary.x = x;
    summary.cost = cost;
    summary.gradient = gradient;
    summary.stop = stop;
    return summary;
  };
  if (gradient.lpNorm<Eigen::Infinity>() <= o.gradient_tolerance) return finish(BfgsStop::gradient);
  for (int k = 0; k < o.max_iterations; ++k) {
    Eigen::VectorXd direction = -inverse_hessian * gradient;
    if (!(direction.dot(gradient) < 0.0)) {  // lost positive definiteness: restart
      inverse_hessian.setIdentity();
      scaled = false;
      direction = -gradient;
    }
    // Before the first update the step length is unknown in the problem's units: try a step
    // of unit length along the steepest descent (N&W sec. 3.5, "initial step length").
    const double first_step = scaled ? 1.0 : 1.0 / std::max(direction.norm(), 1e-300);
    LineSearchPoint start;
    start.value = cost;
    start.slope = direction.dot(gradient);
    start.gradient = gradient;
    LineSearchPoint accepted;
    // A step with sufficient decrease but without the curvature condition is still taken (the
    // update below is skipped if it gives no positive curvature); only no decrease at all stops.
    strong_wolfe_line_search(f, x, direction, start, first_step, o.line_search, accepted,
                             summary.evaluations);
    if (accepted.step <= 0.0) {
      // The decrease the quadratic model predicts for the full step, -g.p/2, below the rounding
      // of F itself cannot be resolved by any line search: F has converged to machine
      // precision, which is the function tolerance at its tightest, not a failure.
      const double rounding = 8.0 * std::numeric_limits<double>::epsilon() * std::abs(cost);
      return finish(-0.5 * start.slope <= rounding ? BfgsStop::function
                                                   : BfgsStop::line_search_failed);
    }
    summary.iterations = k + 1;
    const Eigen::VectorXd s = accepted.step * direction;
    const Eigen::VectorXd y = accepted.gradient - gradient;
    const double previous_cost = cost;
    x += s;
    cost = accepted.value;
    gradient = accepted.gradient;
    if (gradient.lpNorm<Eigen::Infinity>() <= o.gradient_tolerance) {
      return finish(BfgsStop::gradient);
    }
    if (std::abs(previous_cost - cost) <=
        o.function_tolerance * std::max(std::abs(previous_cost), 1e-300)) {
      return finish(BfgsStop::function);
    }
    if (s.lpNorm<Eigen::Infinity>() <=
        o.parameter_tolerance * (x.lpNorm<Eigen::Infinity>() + o.parameter_tolerance)) {
      return finish(BfgsStop::parameter);
    }
    const double curvature = y.dot(s);
    if (curvature > 1e-300) {
      if (!scaled) {  // N&W eq. 6.20
        inverse_hessian = (curvature / y.squaredNorm()) * Eigen::MatrixXd::Identity(n, n);
        scaled = true;
      }
      const double rho = 1.0 / curvature;
      const Eigen::MatrixXd left = Eigen::MatrixXd::Identity(n, n) - rho * s * y.transpose();
      inverse_hessian = left * inverse_hessian * left.transpose() + rho * s * s.transpose();
    }
  }
  return finish(BfgsStop::max_iterations);
}

}  // namespace rave::bfgs
