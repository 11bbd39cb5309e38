#include "rave/pipeline/feasibility_filter.hpp"

#include <numeric>

namespace rave {

bool FeasibilityFilter::accept(double stamp, const Eigen::Vector3d& v) {
  const double norm = v.norm();
  bool feasible = true;
  if (options_.enabled && last_) {
    const double dt = stamp - last_stamp_;
    // Two scans at one instant cannot be told apart by acceleration; only the norm test applies.
    if (dt > 0.0 && (v - *last_).norm() / dt >= options_.max_acceleration) feasible = false;
  }
  if (options_.enabled && feasible && norms_.size() >= static_cast<std::size_t>(options_.window)) {
    const double mean =
        std::accumulate(norms_.begin(), norms_.end(), 0.0) / static_cast<double>(norms_.size());
    if (std::abs(mean - norm) >= options_.max_norm_deviation) feasible = false;
  }
  if (!feasible) return false;
  norms_.push_back(norm);
  while (norms_.size() > static_cast<std::size_t>(options_.window)) norms_.pop_front();
  last_ = v;
  last_stamp_ = stamp;
  return true;
}

void FeasibilityFilter::reset() {
  norms_.clear();
  last_.reset();
  last_stamp_ = 0.0;
}

}  // namespace rave
