// rave/sdk/robust.hpp - what every solver plugin shares around the losses of losses.hpp:
// the per-detection weights, the objective and its gradient, and the covariance at a solution.
//
// One implementation, so that bfgs, ceres and nlopt minimise and report the same objective
//     F(v) = sum_i w_i rho(e_i),  e_i = doppler_i + r_i . v      (Kellner et al., ITSC 2013, eq. 3)
// and give the same covariance at the same solution.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "rave/sdk/doppler.hpp"
#include "rave/sdk/losses.hpp"
#include "rave/sdk/plugin.hpp"

namespace rave::sdk {

// w_i for every detection, 0 for those outside the inlier mask. The host's weights, when given,
// win over the configured mode. For WeightMode::snr: w_i = max(SNR_i, 0) / mean_j max(SNR_j, 0)
// over the used detections, SNR in dB as stored in the detections (the paper's reference code
// divides the SNR value by its mean; see losses.hpp).
// Throws TOO_FEW_DETECTIONS when fewer than `dimensions` detections have a positive weight.
inline std::vector<double> detection_weights(const SolverCall& call, WeightMode mode) {
  const DopplerProblem& p = call.problem;
  const std::size_t n = p.size();
  std::vector<double> w(n, 0.0);
  if (!call.weights.empty()) {
    for (std::size_t i = 0; i < n; ++i) w[i] = call.used(i) ? call.weights[i] : 0.0;
  } else if (mode == WeightMode::snr) {
    if (p.snr.empty()) {
      throw Error(RAVE_STATUS_INVALID_DATA,
                  "weights = \"snr\" but the detections carry no SNR; use weights = \"none\"");
    }
    double sum = 0.0;
    std::size_t used = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!call.used(i)) continue;
      w[i] = std::max(p.snr[i], 0.0);
      sum += w[i];
      ++used;
    }
    if (!(sum > 0.0)) {
      throw Error(RAVE_STATUS_INVALID_DATA,
                  "weights = \"snr\": no used detection has a positive SNR [dB] to weight by");
    }
    const double mean = sum / static_cast<double>(used);
    for (double& wi : w) wi /= mean;
  } else {
    for (std::size_t i = 0; i < n; ++i) w[i] = call.used(i) ? 1.0 : 0.0;
  }
  std::size_t positive = 0;
  for (double wi : w) positive += wi > 0.0 ? 1 : 0;
  // The unknowns: the velocity's dimensions, or a linear model's n (ABI 1.1).
  if (positive < static_cast<std::size_t>(call.unknowns())) {
    const std::string what = call.has_model()
                                 ? std::to_string(call.unknowns()) + "-unknown linear model"
                                 : std::to_string(call.dimensions) + "-D velocity";
    throw Error(RAVE_STATUS_TOO_FEW_DETECTIONS,
                std::to_string(positive) + " usable (inlier, positive-weight) detections for a " +
                    what + "; at least " + std::to_string(call.unknowns()) + " are needed");
  }
  return w;
}

// Refuses a problem whose weighted directions do not span the velocity space: no loss can fix
// that, and an iterative solver would wander along the unobservable direction.
inline void require_observable(const DopplerProblem& p, int dims, const std::vector<double>& w,
                               double max_condition_number = 1e8) {
  NormalEquations ne;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (w[i] > 0.0) ne.add(p, i, w[i]);
  }
  if (!(condition_number(ne, dims) <= max_condition_number)) {
    throw Error(RAVE_STATUS_DEGENERATE,
                "the detection directions do not span the " + std::to_string(dims) +
                    "-D velocity space (normal matrix singular or condition number > " +
                    std::to_string(max_condition_number) + ")");
  }
}

// F(v) = sum_i w_i rho(e_i) once, at a solution (every solver's final_cost): a plain pass over
// the problem, skipping zero weights, without RobustObjective's copy of the used detections.
// The same sum, in the same order, as RobustObjective::value_and_gradient.
inline double robust_cost(const DopplerProblem& p, const std::vector<double>& w,
                          const LossSpec& loss, const Eigen::Vector3d& v) {
  return loss.with_kind([&](auto kind) {
    double cost = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (w[i] == 0.0) continue;
      const double e = p.residual(i, v);
      cost += w[i] * loss.evaluate_squared_as<decltype(kind)::value>(e * e).value;
    }
    return cost;
  });
}

// The objective F and its gradient, over the first `dims` components of v. The detections
// with a non-zero weight are copied once, contiguously, at construction: an iterative solver
// evaluates F tens of times per scan, and after outlier rejection a third of the detections or
// more may carry weight 0. The sums run over the used detections in their original order, so F
// is bit-identical to the sum over all detections that skips the zero weights.
class RobustObjective {
 public:
  RobustObjective(const DopplerProblem& problem, const std::vector<double>& weights, LossSpec loss,
                  int dims)
      : loss_(loss), dims_(dims) {
    std::size_t used = 0;
    for (std::size_t i = 0; i < problem.size(); ++i) used += weights[i] != 0.0 ? 1 : 0;
    // One exact allocation for the five arrays: growing five vectors by push_back cost more
    // than the evaluations at a few thousand detections.
    storage_.resize(5 * used);
    rx_ = storage_.data();
    ry_ = rx_ + used;
    rz_ = ry_ + used;
    doppler_ = rz_ + used;
    weight_ = doppler_ + used;
    size_ = used;
    std::size_t k = 0;
    for (std::size_t i = 0; i < problem.size(); ++i) {
      if (weights[i] == 0.0) continue;
      rx_[k] = problem.rx[i];
      ry_[k] = problem.ry[i];
      rz_[k] = problem.rz[i];
      doppler_[k] = problem.doppler[i];
      weight_[k] = weights[i];
      ++k;
    }
  }
  RobustObjective(const RobustObjective&) = delete;  // the array pointers point into storage_
  RobustObjective& operator=(const RobustObjective&) = delete;

  // F(v); writes dF/dv (z entry 0 in 2-D) when gradient != nullptr. Blocks of kBlock
  // detections in three passes: residuals, the loss (a libm call per detection for most losses;
  // with nothing else live across it, nothing is spilled around it), then the sums, in the
  // order of the detections.
  double value_and_gradient(const Eigen::Vector3d& v, Eigen::Vector3d* gradient) const {
    return loss_.with_kind([&](auto kind) {
      constexpr std::size_t kBlock = 64;
      double e[kBlock], value[kBlock], first[kBlock];
      double cost = 0.0, gx = 0.0, gy = 0.0, gz = 0.0;
      const std::size_t n = size_;
      for (std::size_t begin = 0; begin < n; begin += kBlock) {
        const std::size_t m = std::min(kBlock, n - begin);
        for (std::size_t j = 0; j < m; ++j) e[j] = residual(begin + j, v);
        for (std::size_t j = 0; j < m; ++j) {
          const LossDerivatives d = loss_.evaluate_squared_as<decltype(kind)::value>(e[j] * e[j]);
          value[j] = d.value;
          first[j] = d.first;
        }
        for (std::size_t j = 0; j < m; ++j) {
          const std::size_t i = begin + j;
          cost += weight_[i] * value[j];
          const double scale = weight_[i] * 2.0 * e[j] * first[j];
          gx += scale * rx_[i];
          gy += scale * ry_[i];
          gz += scale * rz_[i];
        }
      }
      if (dims_ == 2) gz = 0.0;
      if (gradient != nullptr) *gradient = Eigen::Vector3d(gx, gy, gz);
      return cost;
    });
  }

  // d^2 F / dv^2 = sum_i w_i rho''(e_i) r_i r_i^T with rho''(e) = 2 f'(s) + 4 s f''(s); with
  // `gauss_newton` the IRLS matrix sum_i w_i 2 f'(s_i) r_i r_i^T instead, which is positive
  // semi-definite for every loss (f' >= 0) where the exact Hessian of a non-convex loss need not
  // be. The z row and column are 0 in 2-D.
  Eigen::Matrix3d hessian(const Eigen::Vector3d& v, bool gauss_newton) const {
    return loss_.with_kind([&](auto kind) {
      Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
      for (std::size_t i = 0; i < size_; ++i) {
        const double e = residual(i, v), s = e * e;
        const LossDerivatives d = loss_.evaluate_squared_as<decltype(kind)::value>(s);
        const double curvature = gauss_newton ? 2.0 * d.first : 2.0 * d.first + 4.0 * s * d.second;
        const Eigen::Vector3d r(rx_[i], ry_[i], rz_[i]);
        h.noalias() += (weight_[i] * curvature) * r * r.transpose();
      }
      if (dims_ == 2) {
        h.row(2).setZero();
        h.col(2).setZero();
      }
      return h;
    });
  }

 private:
  double residual(std::size_t i, const Eigen::Vector3d& v) const {
    return doppler_[i] + rx_[i] * v.x() + ry_[i] * v.y() + rz_[i] * v.z();
  }

  LossSpec loss_;
  int dims_;
  std::vector<double> storage_;
  double *rx_, *ry_, *rz_, *doppler_, *weight_;
  std::size_t size_;
};

// Covariance of the velocity at a solution v of a robust fit: the Gauss-Newton inverse
// (J^T W J)^-1, J_i = r_i, W_i = w_i omega(e_i) with omega the loss's IRLS weight, scaled by the
// robust-weighted residual variance
//     sigma^2 = (sum W_i e_i^2 / sum W_i) * n_eff / (n_eff - dims),  n_eff = (sum W)^2 / sum W^2
// (Kish's effective sample size). With the L2 loss and unit weights this is exactly
// least_squares_covariance (sigma^2 = sum e^2 / (n - dims)); a robust loss that rejects a
// detection (omega -> 0) removes it from both sigma^2 and the information matrix.
// NaN rows and columns for z in 2-D. Throws DEGENERATE when J^T W J is singular.
inline Eigen::Matrix3d robust_covariance(const DopplerProblem& p, int dims,
                                         const std::vector<double>& w, const LossSpec& loss,
                                         const Eigen::Vector3d& v,
                                         double max_condition_number = 1e12) {
  NormalEquations ne;
  double weighted_square_sum = 0.0, weight_square_sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (w[i] == 0.0) continue;
    const double e = p.residual(i, v);
    const double robust_weight = w[i] * loss.irls_weight(e);
    if (!(robust_weight > 0.0)) continue;
    ne.add(p, i, robust_weight);
    weighted_square_sum += robust_weight * e * e;
    weight_square_sum += robust_weight * robust_weight;
  }
  Eigen::Matrix3d cov = Eigen::Matrix3d::Constant(NAN);
  if (!(condition_number(ne, dims) <= max_condition_number)) {
    throw Error(RAVE_STATUS_DEGENERATE,
                "the robust-weighted normal matrix J^T W J at the solution is singular: too few "
                "detections keep a non-zero loss weight (loss_scale too small?)");
  }
  const double n_eff = ne.weight_sum * ne.weight_sum / weight_square_sum;
  if (!(n_eff > dims)) return cov;
  const double sigma2 = weighted_square_sum / ne.weight_sum * n_eff / (n_eff - dims);
  return sigma2 * observable_inverse(ne.hth, dims);
}

}  // namespace rave::sdk
