// The downhill simplex method (Nelder and Mead 1965, with the coefficients and the order of
// steps of Lagarias et al. 1998) for the few unknowns of a noise identification: a filter run
// over a whole drive gives a likelihood but no derivatives, and its gate makes it only piecewise
// smooth, which the simplex does not mind.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

namespace rave::motion::detail {

struct SimplexMinimum {
  Eigen::VectorXd x;
  double value = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  // The simplex shrank below both tolerances before max_evaluations.
  bool converged = false;
};

struct SimplexOptions {
  double step = 0.5;          // the first simplex: start + step along each axis
  int max_evaluations = 200;  // of f
  // Converged when every vertex is within x_tolerance of the best on every axis and within
  // f_tolerance of its value.
  double x_tolerance = 1e-3;
  double f_tolerance = 1e-6;
  // Bounds on x (both empty: none): every point the search tries is projected into the box, so a
  // minimum on a bound is reached and converged on rather than searched for beyond it.
  Eigen::VectorXd lower, upper;
};

// x moved into the box of options.lower and .upper (unchanged without bounds).
inline Eigen::VectorXd project_into_bounds(Eigen::VectorXd x, const SimplexOptions& options) {
  if (options.lower.size() == x.size() && options.upper.size() == x.size())
    x = x.cwiseMax(options.lower).cwiseMin(options.upper);
  return x;
}

// start and a step along each axis, or back from it where the upper bound is closer.
inline std::vector<Eigen::VectorXd> first_simplex(const Eigen::VectorXd& start,
                                                  const SimplexOptions& options) {
  const Eigen::Index n = start.size();
  std::vector<Eigen::VectorXd> vertex(static_cast<std::size_t>(n) + 1,
                                      project_into_bounds(start, options));
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::VectorXd& v = vertex[static_cast<std::size_t>(i) + 1];
    const bool back = options.upper.size() == n && v(i) + options.step > options.upper(i);
    v(i) += back ? -options.step : options.step;
    v = project_into_bounds(v, options);
  }
  return vertex;
}

// Every vertex within x_tolerance of the best on every axis and f_tolerance of its value.
inline bool simplex_converged(const std::vector<Eigen::VectorXd>& vertex,
                              const std::vector<double>& value, std::size_t best,
                              const SimplexOptions& options) {
  for (std::size_t i = 0; i < vertex.size(); ++i) {
    if ((vertex[i] - vertex[best]).cwiseAbs().maxCoeff() > options.x_tolerance ||
        std::abs(value[i] - value[best]) > options.f_tolerance)
      return false;
  }
  return true;
}

// The minimum of f: R^n -> R near `start`. A non-finite f(x) counts as +infinity, so a point
// that f cannot evaluate is never kept.
template <class Function>
SimplexMinimum minimize_simplex(Function&& f, const Eigen::VectorXd& start,
                                const SimplexOptions& options = {}) {
  const Eigen::Index n = start.size();
  auto project = [&](const Eigen::VectorXd& x) { return project_into_bounds(x, options); };
  int evaluations = 0;
  auto value_at = [&](const Eigen::VectorXd& x) {
    ++evaluations;
    const double v = f(x);
    return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
  };
  std::vector<Eigen::VectorXd> vertex = first_simplex(start, options);
  std::vector<double> value(vertex.size());
  for (std::size_t i = 0; i < vertex.size(); ++i) value[i] = value_at(vertex[i]);
  std::vector<std::size_t> order(vertex.size());
  bool converged = false;
  while (true) {
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return value[a] < value[b]; });
    const std::size_t best = order.front(), worst = order.back(), second = order[order.size() - 2];
    converged = simplex_converged(vertex, value, best, options);
    if (converged || evaluations >= options.max_evaluations) break;
    Eigen::VectorXd centroid = Eigen::VectorXd::Zero(n);
    for (std::size_t i : order)
      if (i != worst) centroid += vertex[i];
    centroid /= static_cast<double>(n);
    const Eigen::VectorXd reflected = project(centroid + (centroid - vertex[worst]));
    const double f_reflected = value_at(reflected);
    auto replace_worst = [&](const Eigen::VectorXd& x, double v) {
      vertex[worst] = x;
      value[worst] = v;
    };
    if (f_reflected < value[best]) {
      const Eigen::VectorXd expanded = project(centroid + 2.0 * (centroid - vertex[worst]));
      const double f_expanded = value_at(expanded);
      if (f_expanded < f_reflected) {
        replace_worst(expanded, f_expanded);
      } else {
        replace_worst(reflected, f_reflected);
      }
      continue;
    }
    if (f_reflected < value[second]) {
      replace_worst(reflected, f_reflected);
      continue;
    }
    // Contract: outside (towards the reflected point) when it beat the worst, else inside.
    const bool outside = f_reflected < value[worst];
    // (Both lie between points of the box: no projection needed.)
    const Eigen::VectorXd contracted =
        outside ? Eigen::VectorXd(centroid + 0.5 * (reflected - centroid))
                : Eigen::VectorXd(centroid + 0.5 * (vertex[worst] - centroid));
    const double f_contracted = value_at(contracted);
    if (f_contracted < (outside ? f_reflected : value[worst])) {
      replace_worst(contracted, f_contracted);
      continue;
    }
    // Shrink every vertex towards the best.
    for (std::size_t i : order) {
      if (i == best) continue;
      vertex[i] = vertex[best] + 0.5 * (vertex[i] - vertex[best]);
      value[i] = value_at(vertex[i]);
    }
  }
  const std::size_t best = order.front();
  return {vertex[best], value[best], evaluations, converged};
}

}  // namespace rave::motion::detail
