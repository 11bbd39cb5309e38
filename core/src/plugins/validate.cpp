#include "rave/plugins/validate.hpp"

#include <cmath>
#include <cstdio>

#include "rave/sdk/doppler.hpp"

namespace rave {

std::string vector_text(const Eigen::Vector3d& v) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "(%.6g, %.6g, %.6g)", v(0), v(1), v(2));
  return buffer;
}

namespace {

std::string velocity_problem(const Eigen::Vector3d& velocity, int dimensions) {
  for (int k = 0; k < dimensions; ++k) {
    if (!std::isfinite(velocity(k))) {
      return "a NaN or infinite velocity " + vector_text(velocity);
    }
  }
  if (dimensions == 2 && velocity(2) != 0.0) {
    return "a 2-D velocity with vz = " + std::to_string(velocity(2)) + ", expected 0";
  }
  return {};
}

std::string covariance_problem(const Eigen::Matrix3d& covariance, int dimensions) {
  if (dimensions == 2) {
    for (int k = 0; k < 3; ++k) {
      if (!std::isnan(covariance(2, k)) || !std::isnan(covariance(k, 2))) {
        return "a 2-D covariance whose z row or column is not NaN";
      }
    }
  }
  Eigen::Matrix3d block = Eigen::Matrix3d::Zero();
  block.topLeftCorner(dimensions, dimensions) = covariance.topLeftCorner(dimensions, dimensions);
  const auto observable = covariance.topLeftCorner(dimensions, dimensions);
  if (observable.array().isNaN().all()) return {};  // unknown, not wrong
  if (!observable.allFinite()) {
    return "a covariance with NaN or infinite entries beside finite ones";
  }
  const double scale = std::max(block.cwiseAbs().maxCoeff(), 1e-300);
  if ((block - block.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    return "a covariance that is not symmetric";
  }
  if (sdk::eigenvalue_range(block, dimensions).min < -1e-9 * scale) {
    return "a covariance that is not positive semi-definite";
  }
  return {};
}

}  // namespace

std::string validate_rejector_output(const RejectResult& result, int dimensions) {
  if (std::string problem = velocity_problem(result.velocity, dimensions); !problem.empty()) {
    return "returned " + problem;
  }
  if (result.wrote_past_mask) return "wrote past the mask's capacity";
  uint32_t ones = 0;
  for (std::size_t i = 0; i < result.mask.size(); ++i) {
    if (result.mask[i] > 1) {
      return "left mask flag " + std::to_string(i) + " at " + std::to_string(result.mask[i]) +
             " (expected 0 or 1)";
    }
    ones += result.mask[i];
  }
  if (ones != result.stats.inliers) {
    return "reported " + std::to_string(result.stats.inliers) + " inliers but its mask holds " +
           std::to_string(ones);
  }
  return {};
}

std::string validate_solver_output(const SolveResult& result, int dimensions) {
  if (std::string problem = velocity_problem(result.velocity, dimensions); !problem.empty()) {
    return "returned " + problem;
  }
  if (std::string problem = covariance_problem(result.covariance, dimensions); !problem.empty()) {
    return "returned " + problem;
  }
  return {};
}

}  // namespace rave
