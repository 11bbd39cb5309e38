// rave/sdk/losses.hpp - the one family of robust losses that every rave solver minimises.
//
// Every solver plugin (ls, tls, bfgs, ceres, nlopt) minimises the same objective
//
//     F(v) = sum_{i in inliers} w_i rho(e_i),    e_i = doppler_i + r_i . v,
//
// and reports F at its solution as final_cost, so that costs are comparable between solvers.
//
// Convention (read this before mapping a loss onto another library)
// -----------------------------------------------------------------
// A loss is a function of the SQUARED residual s = e^2, like Ceres' ceres::LossFunction:
//     rho(e) = f(s),   psi(e) = d rho / d e = 2 e f'(s),   IRLS weight omega(e) = psi(e)/e = 2
//     f'(s).
// Every loss is normalised to f(s) = s/2 + O(s^2) near zero: all of them agree with the L2 loss
// e^2/2 on small residuals, the IRLS weight is 1 at e = 0, and the scale c (`loss_scale`, m/s) is
// where the loss starts to down-weight a residual. Ceres' cost is (1/2) sum rho_ceres(s), so a
// Ceres loss with rho_ceres = 2 f minimises exactly F; the mapping is spelled out per loss below.
//
// The losses (c = scale, alpha = Barron's shape)
// ----------------------------------------------
//  l2            f = s/2                                   (Ceres: no loss / TrivialLoss)
//  truncated_l2  f = min(s, c^2)/2                          (Ceres: custom)
//  cauchy        f = c^2/2 log(1 + s/c^2)                   (Ceres: CauchyLoss(c))
//  huber         f = s/2 if s <= c^2, c sqrt(s) - c^2/2     (Ceres: HuberLoss(c))
//  barron        f = c^2 rho_B(sqrt(s), alpha, c=1 on s/c^2), Barron's general and adaptive loss,
//                J. T. Barron, "A General and Adaptive Robust Loss Function", CVPR 2019, eq. 1:
//                  rho_B(x, alpha, c) = |alpha-2|/alpha (((x/c)^2/|alpha-2| + 1)^(alpha/2) - 1),
//                multiplied by c^2 so that it is s/2 near zero; with the exact limits of eq. 2:
//                  alpha = 2:    f = s/2
//                  alpha = 0:    f = c^2 log(1 + s/(2 c^2))    (Ceres: CauchyLoss(sqrt(2) c))
//                  alpha = -inf: f = c^2 (1 - exp(-s/(2 c^2)))
//  geman_mcclure Barron alpha = -2:  f = 2 c^2 s / (s + 4 c^2)            (Ceres: custom)
//  welsch        Barron alpha = -inf (Welsch / Leclerc)                   (Ceres: custom)
//  l1_l2         Barron alpha = 1:   f = c^2 (sqrt(1 + s/c^2) - 1)         (Ceres: SoftLOneLoss(c))
//  charbonnier   Barron alpha = 1 as well. Barron (sec. 1) notes that Charbonnier, pseudo-Huber
//                and L1-L2 are one function; with every loss normalised to s/2 near zero (above)
//                the classic forms sqrt(e^2 + c^2) - c and 2(sqrt(1 + e^2/2) - 1) differ from it
//                only by the factor c and by c = sqrt(2). Both names are accepted because both
//                appear in the literature; they give bit-identical results.
//
// Per-detection weights w_i
// -------------------------
// `weights = "none"`: w_i = 1. `weights = "snr"`: w_i = SNR_i / mean(SNR) over the used
// detections, with SNR taken as given in the detections, i.e. in dB, as the paper's reference
// code does (the SNR value divided by its mean) for its weighted LS and TLS. A detection with a
// negative dB SNR (below the noise floor) gets weight 0. See robust.hpp: detection_weights().
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "rave/sdk/options.hpp"
#include "rave/sdk/plugin.hpp"

namespace rave::sdk {

enum class LossKind {
  l2,
  truncated_l2,
  cauchy,
  huber,
  barron,
  geman_mcclure,
  welsch,
  l1_l2,
  charbonnier,
};

inline constexpr std::array<std::string_view, 9> kLossNames = {
    "l2",     "truncated_l2", "cauchy",     "huber", "barron", "geman_mcclure",
    "welsch", "l1_l2",        "charbonnier"};

inline std::string_view loss_name(LossKind kind) {
  return kLossNames[static_cast<std::size_t>(kind)];
}

// The value of a loss and its first two derivatives with respect to s = e^2 (Ceres' layout,
// but of f = rho_ceres / 2: see the convention above).
struct LossDerivatives {
  double value = 0.0;   // f(s) = rho(e)
  double first = 0.0;   // f'(s)
  double second = 0.0;  // f''(s)
};

// A loss with its parameters; an aggregate, read from the config by loss_options().
struct LossSpec {
  LossKind kind = LossKind::l2;
  double scale = 0.1;  // c [m/s], > 0; unused by l2
  double alpha = 1.0;  // Barron's shape, any value in [-inf, +inf); used by `barron` only

  // Barron's shape of the special cases (NaN for the losses outside Barron's family).
  double barron_shape() const {
    switch (kind) {
      case LossKind::l2:
        return 2.0;
      case LossKind::barron:
        return alpha;
      case LossKind::geman_mcclure:
        return -2.0;
      case LossKind::welsch:
        return -std::numeric_limits<double>::infinity();
      case LossKind::l1_l2:
      case LossKind::charbonnier:
        return 1.0;
      default:
        return std::numeric_limits<double>::quiet_NaN();
    }
  }

  // Calls fn(std::integral_constant<LossKind, kind>{}): a loop over detections written inside
  // fn is compiled once per loss with the loss fixed, so the switch below runs once per loop
  // instead of once per detection, and what the loop does not use (f'' in a gradient) is dropped.
  template <class Fn>
  decltype(auto) with_kind(Fn&& fn) const {
    using K = LossKind;
    switch (kind) {
      case K::l2:
        return fn(std::integral_constant<K, K::l2>{});
      case K::truncated_l2:
        return fn(std::integral_constant<K, K::truncated_l2>{});
      case K::cauchy:
        return fn(std::integral_constant<K, K::cauchy>{});
      case K::huber:
        return fn(std::integral_constant<K, K::huber>{});
      case K::barron:
        return fn(std::integral_constant<K, K::barron>{});
      case K::geman_mcclure:
        return fn(std::integral_constant<K, K::geman_mcclure>{});
      case K::welsch:
        return fn(std::integral_constant<K, K::welsch>{});
      case K::l1_l2:
        return fn(std::integral_constant<K, K::l1_l2>{});
      case K::charbonnier:
        break;
    }
    return fn(std::integral_constant<K, K::charbonnier>{});
  }

  // f, f', f'' at s = e^2 >= 0, for the loss K (== kind; see with_kind).
  template <LossKind K>
  LossDerivatives evaluate_squared_as(double s) const {
    const double c2 = scale * scale;
    if constexpr (K == LossKind::l2) {
      return {0.5 * s, 0.5, 0.0};
    } else if constexpr (K == LossKind::truncated_l2) {
      if (s < c2) return {0.5 * s, 0.5, 0.0};
      return {0.5 * c2, 0.0, 0.0};
    } else if constexpr (K == LossKind::cauchy) {
      const double u = 1.0 + s / c2;
      return {0.5 * c2 * std::log1p(s / c2), 0.5 / u, -0.5 / (c2 * u * u)};
    } else if constexpr (K == LossKind::huber) {
      if (s <= c2) return {0.5 * s, 0.5, 0.0};
      const double root = std::sqrt(s);
      return {scale * root - 0.5 * c2, 0.5 * scale / root, -0.25 * scale / (s * root)};
    } else {
      return barron(s, barron_shape(), c2);
    }
  }

  // f, f', f'' at s = e^2 >= 0.
  LossDerivatives evaluate_squared(double s) const {
    return with_kind([&](auto k) { return evaluate_squared_as<decltype(k)::value>(s); });
  }

  double rho(double e) const { return evaluate_squared(e * e).value; }
  // d rho / d e.
  double psi(double e) const { return 2.0 * e * evaluate_squared(e * e).first; }
  // psi(e) / e, the weight of iteratively reweighted least squares; 1 at e = 0.
  double irls_weight(double e) const { return 2.0 * evaluate_squared(e * e).first; }

  // Barron's eq. 1 scaled by c^2, in s; the removable singularities at alpha = 2 and 0 and the
  // limit alpha -> -inf (eq. 2) are evaluated exactly. expm1/log1p keep the general case
  // accurate near the limits, so that it is continuous with them (tested).
  static LossDerivatives barron(double s, double alpha, double c2) {
    if (alpha == 2.0) return {0.5 * s, 0.5, 0.0};
    const double x2 = s / c2;  // (x/c)^2
    if (alpha == 0.0) {
      const double u = 1.0 + 0.5 * x2;
      return {c2 * std::log1p(0.5 * x2), 0.5 / u, -0.25 / (c2 * u * u)};
    }
    if (std::isinf(alpha)) {  // -inf (Welsch); +inf is refused by loss_options' range
      const double g = std::exp(-0.5 * x2);
      return {-c2 * std::expm1(-0.5 * x2), 0.5 * g, -0.25 * g / c2};
    }
    const double b = std::abs(alpha - 2.0);
    const double log_u = std::log1p(x2 / b);  // log(u), u = (x/c)^2/|alpha-2| + 1
    const double value = c2 * (b / alpha) * std::expm1(0.5 * alpha * log_u);
    const double first = 0.5 * std::exp((0.5 * alpha - 1.0) * log_u);
    // f'' = (alpha/2 - 1) / (c^2 b) * (1/2) u^(alpha/2 - 2) = sign(alpha - 2) u^(alpha/2-2) / (4
    // c^2)
    const double second = (alpha > 2.0 ? 0.25 : -0.25) * std::exp((0.5 * alpha - 2.0) * log_u) / c2;
    return {value, first, second};
  }
};

// How the per-detection weights w_i are chosen when the host passes none.
enum class WeightMode { none, snr };

inline constexpr std::array<std::string_view, 2> kWeightModeNames = {"none", "snr"};

// The `weights` option ("none" or "snr") over a WeightMode field.
template <class Options>
Option<Options> weights_option(WeightMode Options::*weights, const char* help) {
  return choice("weights", weights, {{"none", WeightMode::none}, {"snr", WeightMode::snr}}, help);
}

// The options `loss`, `loss_scale`, `barron_alpha` and `weights` of every iterative solver, over
// the LossSpec and WeightMode fields of its options struct (whose initializers are the
// defaults): one declaration and one help text for bfgs, ceres and nlopt.
template <class Options>
std::vector<Option<Options>> loss_options(LossSpec Options::*loss, WeightMode Options::*weights) {
  Choices<LossKind> kinds;
  for (std::size_t i = 0; i < kLossNames.size(); ++i) {
    kinds.emplace_back(kLossNames[i], static_cast<LossKind>(i));
  }
  // Any shape from -inf (Welsch) upwards; +inf is not a loss (Barron's eq. 2 has no such limit
  // that stays bounded near zero), so the upper bound is the largest finite double.
  const Range any_finite_or_minus_infinity{std::nullopt, std::numeric_limits<double>::max()};
  return {
      choice("loss", under(loss, path(&LossSpec::kind)), kinds,
             "Loss rho: l2, truncated_l2, cauchy, huber, barron, geman_mcclure, welsch, l1_l2 or "
             "charbonnier (rave/sdk/losses.hpp)."),
      option("loss_scale", under(loss, path(&LossSpec::scale)), Range::greater_than(0.0),
             "Scale c of the loss [m/s], where it starts to down-weight a residual; > 0."),
      option("barron_alpha", under(loss, path(&LossSpec::alpha)), any_finite_or_minus_infinity,
             "Shape alpha of the barron loss (Barron, CVPR 2019), from -inf to any finite value; "
             "2 = L2, 0 = Cauchy-like, -2 = Geman-McClure."),
      weights_option(weights,
                     "Per-detection weights: \"none\" or \"snr\" (SNR [dB] / its mean "
                     "over the inliers)."),
  };
}

// The `loss` option of a closed-form solver (ls, tls): "l2" is the one value accepted, and any
// other is refused with where to go instead, since a robust loss has no closed form.
template <class Options>
Option<Options> closed_form_loss_option(const char* plugin, const char* help) {
  return {"loss", RAVE_VALUE_STRING, help,
          [plugin](ConfigReader& config, Options&) {
            static constexpr std::string_view kOnlyL2[] = {"l2"};
            try {
              config.get_string("loss", "l2", kOnlyL2);
            } catch (const ConfigError& e) {
              throw ConfigError(e.entry_index(),
                                std::string(e.what()) + ": " + plugin +
                                    " is a closed form of the L2 loss only; use the bfgs, ceres "
                                    "or nlopt solver for a robust loss");
            }
          },
          [](const Options&) { return std::string("\"l2\""); }};
}

// The `max_condition_number` option of a closed-form solver (ls, tls): the largest condition
// number of H^T W H it accepts before refusing the fit as degenerate.
template <class Options>
Option<Options> max_condition_number_option(double Options::*field) {
  return option("max_condition_number", field, Range::at_least(1.0),
                "Largest condition number of H^T W H accepted before the fit is refused as "
                "degenerate; >= 1.");
}

}  // namespace rave::sdk
