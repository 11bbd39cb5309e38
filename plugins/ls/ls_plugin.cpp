// ls - closed-form least squares on the inliers (Kellner et al., "Instantaneous ego-motion
// estimation using Doppler radar", ITSC 2013, eq. 3-5: H v = -doppler solved by the normal
// equations). With weights = "snr" it is the paper's weighted least squares (WLS): the normal
// equations (H^T W H) v = H^T W (-doppler), W = diag(SNR_i / mean SNR), see rave/sdk/losses.hpp.
//
// Covariance: sigma^2 (H^T W H)^-1 with sigma^2 = sum w e^2 / (n - dims), the unbiased residual
// variance (sdk::least_squares_covariance). final_cost = sum w_i e_i^2 / 2, the L2 loss of
// losses.hpp, so that it compares with the iterative solvers run with loss = "l2".
// With a linear model (ABI 1.1) the same on its rows: (A^T W A) x = -A^T W b, n x n.
//
// ABI 1.1 (RAVE_CAPABILITY_ROW_SCALE): with the host's per-detection noise scales s_i the fit is
// weighted by w_i = 1 / s_i^2 (instead of the configured weights); without a model the
// covariance is then (H^T W H)^-1, not rescaled by the residual variance: the scales are the
// noise model, and a rescale would hide a wrong one from the NEES (it would also read a lucky
// scan as precise). With a model it stays rescaled.
#include <string>
#include <vector>

#include "rave/sdk/doppler.hpp"
#include "rave/sdk/losses.hpp"
#include "rave/sdk/model_robust.hpp"
#include "rave/sdk/plugin.hpp"
#include "rave/sdk/robust.hpp"

namespace {

using rave::sdk::ConfigReader;

struct LeastSquaresOptions {
  rave::sdk::WeightMode weights = rave::sdk::WeightMode::none;
  double max_condition_number = 1e8;  // of H^T W H; beyond it the fit is refused as degenerate
};

const rave::sdk::OptionTable<LeastSquaresOptions> kLeastSquaresOptions{{
    rave::sdk::closed_form_loss_option<LeastSquaresOptions>(
        "ls",
        "Loss to minimise; a closed form exists for \"l2\" only, which is the one value "
        "accepted."),
    rave::sdk::weights_option(&LeastSquaresOptions::weights,
                              "Per-detection weights: \"none\" (LS) or \"snr\" (WLS: SNR [dB] "
                              "divided by its mean over the inliers)."),
    rave::sdk::max_condition_number_option(&LeastSquaresOptions::max_condition_number),
}};

class LeastSquaresSolver final : public rave::sdk::Solver {
 public:
  static constexpr rave_capabilities capabilities =
      RAVE_CAPABILITY_LINEAR_MODEL | RAVE_CAPABILITY_ROW_SCALE;

  explicit LeastSquaresSolver(ConfigReader& config) : options_(kLeastSquaresOptions.read(config)) {}

  void solve(const rave::sdk::SolverCall& call, rave::sdk::SolverResult& result) override {
    const rave::sdk::DopplerProblem& p = call.problem;
    const bool scaled = !call.row_scale.empty();
    const std::vector<double> w =
        scaled ? inverse_square_scales(call) : rave::sdk::detection_weights(call, options_.weights);
    double weighted_square_sum = 0.0;
    if (call.has_model()) {
      const rave::sdk::ModelNormalEquations ne = rave::sdk::weighted_normal_equations(p, w);
      result.solution = solved(rave::sdk::solve_normal_equations(ne, p, max_condition()), p, w,
                               weighted_square_sum);
      result.solution_covariance = rave::sdk::least_squares_covariance(ne, weighted_square_sum);
    } else {
      rave::sdk::NormalEquations ne;
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (w[i] > 0.0) ne.add(p, i, w[i]);
      }
      result.velocity = solved(rave::sdk::solve_normal_equations(ne, p, max_condition()), p, w,
                               weighted_square_sum);
      result.covariance =
          scaled ? rave::sdk::observable_inverse(ne.hth, call.dimensions)
                 : rave::sdk::least_squares_covariance(ne, call.dimensions, weighted_square_sum);
    }
    result.final_cost = 0.5 * weighted_square_sum;
    result.iterations = 0;
    result.termination = RAVE_TERMINATION_CLOSED_FORM;
  }

 private:
  // 1 / s_i^2 for the used detections, 0 for the others; at least `dimensions` of them.
  static std::vector<double> inverse_square_scales(const rave::sdk::SolverCall& call) {
    std::vector<double> w(call.problem.size(), 0.0);
    std::size_t used = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (!call.used(i)) continue;
      w[i] = 1.0 / (call.row_scale[i] * call.row_scale[i]);
      ++used;
    }
    if (used < static_cast<std::size_t>(call.dimensions)) {
      throw rave::sdk::Error(RAVE_STATUS_TOO_FEW_DETECTIONS,
                             "ls: " + std::to_string(used) + " inliers for a " +
                                 std::to_string(call.dimensions) + "-D fit");
    }
    return w;
  }

  double max_condition() const { return options_.max_condition_number; }

  // The solution, or DEGENERATE; adds up sum w e^2 at it. Model: the velocity or the model's x.
  template <class Model>
  static Model solved(const std::optional<Model>& x, const rave::sdk::DopplerProblem& p,
                      const std::vector<double>& w, double& weighted_square_sum) {
    if (!x) {
      throw rave::sdk::Error(RAVE_STATUS_DEGENERATE,
                             "ls: the normal matrix H^T W H is singular or its condition number "
                             "exceeds max_condition_number: the directions do not span the "
                             "velocity space");
    }
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (w[i] == 0.0) continue;
      const double e = p.residual(i, *x);
      weighted_square_sum += w[i] * e * e;
    }
    return *x;
  }

  LeastSquaresOptions options_;
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_solver<LeastSquaresSolver>(
    "ls", "1.0.0", "Closed-form (weighted) least squares on the inliers", kLeastSquaresOptions))
