// rave/pipeline/feasibility_filter.hpp - stage 5: reject physically implausible estimates.
//
// The sliding-window filter of the RAVE paper's Algorithm 1. It keeps the norms of the last N
// accepted estimates. A new estimate v_k at time t_k is accepted when
//   |v_k - v_last| / (t_k - t_last) < a_max          (always, once there is a last estimate), and
//   | mean(window norms) - |v_k| |  < T1               (once the window holds N norms).
// Accepted estimates enter the window and become the warm start of the next scan.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <optional>

#include "rave/config.hpp"

namespace rave {

class FeasibilityFilter {
 public:
  explicit FeasibilityFilter(const FilterOptions& options) : options_(options) {}

  // Tests v at `stamp`; when accepted (or when the filter is disabled) v becomes the last
  // accepted estimate.
  bool accept(double stamp, const Eigen::Vector3d& v);

  // The last accepted estimate: the prior for the next scan.
  std::optional<Eigen::Vector3d> last() const { return last_; }
  void reset();

 private:
  FilterOptions options_;
  std::deque<double> norms_;
  std::optional<Eigen::Vector3d> last_;
  double last_stamp_ = 0.0;
};

}  // namespace rave
