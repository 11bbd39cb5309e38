// ceres_losses.hpp - the losses of rave/sdk/losses.hpp as ceres::LossFunction objects that
// minimise EXACTLY the same objective.
//
// Ceres minimises (1/2) sum_i rho_ceres(s_i), s_i = e_i^2 (ceres/loss_function.h), and
// losses.hpp defines each loss as f(s) with rho(e) = f(s), so the mapping is rho_ceres = 2 f:
//   l2                      -> nullptr (Ceres' trivial loss: rho = s = 2 (s/2))
//   huber(c)                -> HuberLoss(c):       s or 2 c sqrt(s) - c^2      = 2 f
//   cauchy(c)               -> CauchyLoss(c):      c^2 log(1 + s/c^2)          = 2 f
//   barron alpha=0 (c)      -> CauchyLoss(sqrt2 c): 2 c^2 log(1 + s/(2 c^2))   = 2 f
//   l1_l2, charbonnier, barron alpha=1 (c)
//                           -> SoftLOneLoss(c):    2 c^2 (sqrt(1 + s/c^2) - 1) = 2 f
//   everything else         -> LossSpecLoss: 2 f, 2 f', 2 f'' from losses.hpp itself.
// Ceres' TukeyLoss is not used: Tukey's biweight is not in the family (Barron's alpha -> -inf
// is Welsch, not Tukey). The per-detection weight w_i multiplies the loss (ceres::ScaledLoss),
// never the residual, because w rho(e) != rho(sqrt(w) e) for a robust rho.
#pragma once

#include <ceres/loss_function.h>

#include <cmath>
#include <memory>

#include "rave/sdk/losses.hpp"

namespace rave::ceres_solver {

// Any loss of losses.hpp, evaluated by losses.hpp (for the ones Ceres does not have).
class LossSpecLoss final : public ceres::LossFunction {
 public:
  explicit LossSpecLoss(const rave::sdk::LossSpec& spec) : spec_(spec) {}
  void Evaluate(double s, double rho[3]) const override {
    const rave::sdk::LossDerivatives d = spec_.evaluate_squared(s);
    rho[0] = 2.0 * d.value;
    rho[1] = 2.0 * d.first;
    rho[2] = 2.0 * d.second;
  }

 private:
  rave::sdk::LossSpec spec_;
};

// The Ceres loss of `spec` (nullptr for L2), owned by the caller.
inline std::unique_ptr<ceres::LossFunction> make_ceres_loss(const rave::sdk::LossSpec& spec) {
  using rave::sdk::LossKind;
  const double c = spec.scale;
  const double alpha = spec.barron_shape();
  if (spec.kind == LossKind::l2 || alpha == 2.0) return nullptr;
  if (spec.kind == LossKind::huber) return std::make_unique<ceres::HuberLoss>(c);
  if (spec.kind == LossKind::cauchy) return std::make_unique<ceres::CauchyLoss>(c);
  if (alpha == 0.0) return std::make_unique<ceres::CauchyLoss>(std::sqrt(2.0) * c);
  if (alpha == 1.0) return std::make_unique<ceres::SoftLOneLoss>(c);
  return std::make_unique<LossSpecLoss>(spec);
}

}  // namespace rave::ceres_solver
