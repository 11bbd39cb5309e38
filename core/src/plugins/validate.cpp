#include "rave/plugins/validate.hpp"

#include <algorithm>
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

std::string solution_problem(const Solution& solution) {
  if (!solution.allFinite()) {
    std::string text = "a NaN or infinite model solution (";
    for (Eigen::Index k = 0; k < solution.size(); ++k) {
      text += (k > 0 ? ", " : "") + std::to_string(solution(k));
    }
    return text + ")";
  }
  return {};
}

// An n x n covariance of a model's unknowns: all NaN (unknown), or finite, symmetric and
// positive semi-definite to 1e-9 of its largest entry, as the velocity's observable block.
std::string model_covariance_problem(const SolutionCovariance& covariance, Eigen::Index n) {
  if (covariance.rows() != n || covariance.cols() != n) return "a covariance of the wrong size";
  if (covariance.array().isNaN().all()) return {};
  if (!covariance.allFinite())
    return "a covariance with NaN or infinite entries beside finite ones";
  const double scale = std::max(covariance.cwiseAbs().maxCoeff(), 1e-300);
  if ((covariance - covariance.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    return "a covariance that is not symmetric";
  }
  if (sdk::symmetric_eigenvalues(sdk::SolutionMatrix(covariance))(0) < -1e-9 * scale) {
    return "a covariance that is not positive semi-definite";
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

// The flags of one mask: each 0 or 1; their number of 1s in *ones.
std::string mask_problem(const uint8_t* mask, std::size_t count, uint32_t* ones) {
  *ones = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (mask[i] > 1) {
      return "left mask flag " + std::to_string(i) + " at " + std::to_string(mask[i]) +
             " (expected 0 or 1)";
    }
    *ones += mask[i];
  }
  return {};
}

// Hypothesis k against the rule of plugin.h: finite solution (z 0 in 2-D without a model),
// inliers <= count, covariance as a solver's (or all NaN), a mask (when asked for) whose 1s are
// its inliers.
std::string hypothesis_problem(const Hypothesis& h, std::size_t count, int dimensions, bool model) {
  if (model) {
    if (std::string p = solution_problem(h.solution); !p.empty()) return p;
    if (std::string p = model_covariance_problem(h.covariance, h.solution.size()); !p.empty()) {
      return p;
    }
  } else {
    if (h.solution.size() != 3)
      return "a solution of " + std::to_string(h.solution.size()) + " values";
    const Eigen::Vector3d v = h.solution;
    if (std::string p = velocity_problem(v, dimensions); !p.empty()) return p;
    if (h.covariance.rows() != 3 || h.covariance.cols() != 3)
      return "a covariance of the wrong size";
    if (std::string p = covariance_problem(h.covariance, dimensions); !p.empty()) return p;
  }
  if (h.inliers > count) {
    return std::to_string(h.inliers) + " inliers of " + std::to_string(count) + " detections";
  }
  if (!h.mask.empty()) {
    uint32_t ones = 0;
    if (std::string p = mask_problem(h.mask.data(), h.mask.size(), &ones); !p.empty()) return p;
    if (ones != h.inliers) {
      return std::to_string(h.inliers) + " inliers but its mask holds " + std::to_string(ones);
    }
  }
  return {};
}

// The hypotheses of an answer (ABI 1.1): within the capacity, each valid, the first equal to
// the 1.0 fields (velocity or model solution, inlier count, mask).
std::string hypotheses_problem(const RejectResult& result, int dimensions) {
  if (result.wrote_too_many_hypotheses) return "wrote more hypotheses than their capacity";
  const bool model = result.solution.size() > 0;
  for (std::size_t k = 0; k < result.hypotheses.size(); ++k) {
    const Hypothesis& h = result.hypotheses[k];
    if (std::string p = hypothesis_problem(h, result.mask.size(), dimensions, model); !p.empty()) {
      return "hypothesis " + std::to_string(k) + ": " + p;
    }
  }
  if (result.hypotheses.empty()) return {};
  const Hypothesis& best = result.hypotheses.front();
  const Solution first = model ? result.solution : Solution(Eigen::Vector3d(result.velocity));
  bool same = best.solution.size() == first.size() && best.inliers == result.stats.inliers;
  for (Eigen::Index k = 0; same && k < first.size(); ++k) {
    const bool observable = model || k < dimensions;
    same = !observable || best.solution(k) == first(k);
  }
  if (!same) {
    return "hypothesis 0 (" + std::to_string(best.inliers) +
           " inliers) differs from the answer's own solution and inlier count (" +
           std::to_string(result.stats.inliers) + " inliers)";
  }
  if (!best.mask.empty() && !std::equal(best.mask.data(), best.mask.data() + best.mask.size(),
                                        result.mask.begin(), result.mask.end())) {
    return "hypothesis 0's mask differs from the inlier mask";
  }
  return {};
}

}  // namespace

std::string validate_rejector_output(const RejectResult& result, int dimensions) {
  if (result.solution.size() > 0) {  // a linear model: the velocity fields are unspecified
    if (std::string problem = solution_problem(result.solution); !problem.empty()) {
      return "returned " + problem;
    }
  } else if (std::string problem = velocity_problem(result.velocity, dimensions);
             !problem.empty()) {
    return "returned " + problem;
  }
  if (result.wrote_past_mask) return "wrote past the mask's capacity";
  uint32_t ones = 0;
  if (std::string problem = mask_problem(result.mask.data(), result.mask.size(), &ones);
      !problem.empty()) {
    return problem;
  }
  if (ones != result.stats.inliers) {
    return "reported " + std::to_string(result.stats.inliers) + " inliers but its mask holds " +
           std::to_string(ones);
  }
  if (std::string problem = hypotheses_problem(result, dimensions); !problem.empty()) {
    return "returned " + problem;
  }
  return {};
}

std::string validate_solver_output(const SolveResult& result, int dimensions) {
  if (result.solution.size() > 0) {  // a linear model: the velocity fields are unspecified
    if (std::string problem = solution_problem(result.solution); !problem.empty()) {
      return "returned " + problem;
    }
    if (std::string problem =
            model_covariance_problem(result.solution_covariance, result.solution.size());
        !problem.empty()) {
      return "returned " + problem;
    }
    return {};
  }
  if (std::string problem = velocity_problem(result.velocity, dimensions); !problem.empty()) {
    return "returned " + problem;
  }
  if (std::string problem = covariance_problem(result.covariance, dimensions); !problem.empty()) {
    return "returned " + problem;
  }
  return {};
}

}  // namespace rave
