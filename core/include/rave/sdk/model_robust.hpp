// rave/sdk/model_robust.hpp - what the solver plugins share for a linear model (ABI 1.1,
// RAVE_CAPABILITY_LINEAR_MODEL): the objective, its gradient and Hessian, the cost and the
// covariance at a solution, over n unknowns x with residuals e_i = b_i + a_i . x.
//
// The model counterpart of robust.hpp, with the same formulas (F(x) = sum_i w_i rho(e_i), the
// Gauss-Newton covariance with the robust-weighted residual variance and Kish's effective sample
// size); a separate unit because the Doppler path there is 3-vector arithmetic whose results
// must not change by a bit. For a single radar's model (a_i = r_i, b_i = doppler_i) both give
// the same answers to rounding. The per-detection weights are robust.hpp's detection_weights.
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

// The normal equations of the rows with w_i > 0, weighted by w_i.
inline ModelNormalEquations weighted_normal_equations(const DopplerProblem& p,
                                                      const std::vector<double>& w) {
  ModelNormalEquations ne(p.unknowns);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (w[i] > 0.0) ne.add(p, i, w[i]);
  }
  return ne;
}

// Refuses a model whose weighted rows do not determine its n unknowns (RAVE_STATUS_DEGENERATE):
// e.g. a rig whose radars all sit on one line cannot see the yaw rate.
inline void require_observable_model(const DopplerProblem& p, const std::vector<double>& w,
                                     double max_condition_number = 1e8) {
  if (!(condition_number(weighted_normal_equations(p, w)) <= max_condition_number)) {
    throw Error(RAVE_STATUS_DEGENERATE,
                "the linear model's rows do not determine its " + std::to_string(p.unknowns) +
                    " unknowns (normal matrix singular or condition number > " +
                    std::to_string(max_condition_number) + ")");
  }
}

// F(x) = sum_i w_i rho(e_i) and its derivatives over the rows with w_i != 0, copied once.
class ModelObjective {
 public:
  ModelObjective(const DopplerProblem& p, const std::vector<double>& w, LossSpec loss)
      : loss_(loss), n_(p.unknowns) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (w[i] == 0.0) continue;
      const double* a = p.rows.data() + i * static_cast<std::size_t>(n_);
      rows_.insert(rows_.end(), a, a + n_);
      b_.push_back(p.doppler[i]);
      w_.push_back(w[i]);
    }
  }

  int unknowns() const { return n_; }

  // F(x); writes dF/dx when gradient != nullptr.
  double value_and_gradient(const Solution& x, Solution* gradient) const {
    return loss_.with_kind([&](auto kind) {
      double cost = 0.0;
      Solution g = Solution::Zero(n_);
      for (std::size_t i = 0; i < b_.size(); ++i) {
        const double e = residual(i, x);
        const LossDerivatives d = loss_.evaluate_squared_as<decltype(kind)::value>(e * e);
        cost += w_[i] * d.value;
        g.noalias() += (w_[i] * 2.0 * e * d.first) * row(i);
      }
      if (gradient != nullptr) *gradient = g;
      return cost;
    });
  }

  // d^2 F / dx^2, or with `gauss_newton` the IRLS matrix sum_i w_i 2 f'(s_i) a_i a_i^T (positive
  // semi-definite for every loss), as RobustObjective::hessian.
  SolutionMatrix hessian(const Solution& x, bool gauss_newton) const {
    return loss_.with_kind([&](auto kind) {
      SolutionMatrix h = SolutionMatrix::Zero(n_, n_);
      for (std::size_t i = 0; i < b_.size(); ++i) {
        const double e = residual(i, x), s = e * e;
        const LossDerivatives d = loss_.evaluate_squared_as<decltype(kind)::value>(s);
        const double curvature = gauss_newton ? 2.0 * d.first : 2.0 * d.first + 4.0 * s * d.second;
        const Solution a = row(i);
        h.noalias() += (w_[i] * curvature) * a * a.transpose();
      }
      return h;
    });
  }

 private:
  Solution row(std::size_t i) const {
    return Eigen::Map<const Eigen::VectorXd>(rows_.data() + i * static_cast<std::size_t>(n_), n_);
  }
  double residual(std::size_t i, const Solution& x) const {
    const double* a = rows_.data() + i * static_cast<std::size_t>(n_);
    double e = b_[i];
    for (int k = 0; k < n_; ++k) e += a[k] * x(k);
    return e;
  }

  LossSpec loss_;
  int n_;
  std::vector<double> rows_, b_, w_;
};

// F(x) at a solution (a solver's final_cost).
inline double robust_cost(const DopplerProblem& p, const std::vector<double>& w,
                          const LossSpec& loss, const Solution& x) {
  double cost = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (w[i] == 0.0) continue;
    const double e = p.residual(i, x);
    cost += w[i] * loss.rho(e);
  }
  return cost;
}

// The covariance of x at a robust solution, as robust.hpp's robust_covariance: sigma^2
// (A^T W A)^-1 with W_i = w_i omega(e_i) and sigma^2 = (sum W e^2 / sum W) n_eff / (n_eff - n),
// n_eff = (sum W)^2 / sum W^2; all NaN without redundancy. Throws DEGENERATE when A^T W A is
// singular.
inline SolutionMatrix robust_covariance(const DopplerProblem& p, const std::vector<double>& w,
                                        const LossSpec& loss, const Solution& x,
                                        double max_condition_number = 1e12) {
  const int n = p.unknowns;
  ModelNormalEquations ne(n);
  double weighted_square_sum = 0.0, weight_square_sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (w[i] == 0.0) continue;
    const double e = p.residual(i, x);
    const double robust_weight = w[i] * loss.irls_weight(e);
    if (!(robust_weight > 0.0)) continue;
    ne.add(p, i, robust_weight);
    weighted_square_sum += robust_weight * e * e;
    weight_square_sum += robust_weight * robust_weight;
  }
  if (!(condition_number(ne) <= max_condition_number)) {
    throw Error(RAVE_STATUS_DEGENERATE,
                "the robust-weighted normal matrix A^T W A of the linear model is singular at "
                "the solution: too few rows keep a non-zero loss weight (loss_scale too small?)");
  }
  const double n_eff = ne.weight_sum * ne.weight_sum / weight_square_sum;
  if (!(n_eff > n)) return SolutionMatrix::Constant(n, n, NAN);
  const double sigma2 = weighted_square_sum / ne.weight_sum * n_eff / (n_eff - n);
  return sigma2 * positive_definite_inverse(ne.hth);
}

}  // namespace rave::sdk
