// The motion layer's Kalman update of one state axis by a direct scalar measurement (the body
// filter's no-slip vy = 0, and a gyro's wz in both fusions' filters).
#pragma once

#include <Eigen/Core>

namespace rave::motion::detail {

// x, P updated by the measurement x[axis] = value with standard deviation sigma (H = e_axis).
template <class State, class Covariance>
void measure_axis(State& x, Covariance& p, Eigen::Index axis, double value, double sigma) {
  const double s = p(axis, axis) + sigma * sigma;
  const State gain = p.col(axis) / s;
  x += gain * (value - x(axis));
  p -= gain * p.row(axis);
  p = (0.5 * (p + p.transpose())).eval();  // symmetric against rounding
}

}  // namespace rave::motion::detail
