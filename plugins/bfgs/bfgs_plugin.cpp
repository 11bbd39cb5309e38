// bfgs - robust ego-velocity by minimising F(v) = sum_i w_i rho(e_i), e_i = doppler_i + r_i . v
// (Kellner et al., ITSC 2013, eq. 3; rho from rave/sdk/losses.hpp, e.g. Barron, CVPR 2019,
// eq. 1) with dense BFGS and a strong-Wolfe line search (Nocedal & Wright 2006, eq. 6.17 and
// Algorithms 3.5-3.6; see bfgs_minimizer.hpp). This is the paper's solver. It starts from the
// call's initial velocity (warm start from the rejector or the previous scan): with a
// non-convex loss (cauchy, geman_mcclure, welsch, truncated_l2, barron with alpha < 1) the
// result is the local minimum of that basin.
//
// Covariance: sdk::robust_covariance at the solution (Gauss-Newton with the IRLS weights).
// With a linear model (ABI 1.1) the same over its n unknowns (rave/sdk/model_robust.hpp),
// starting from the call's initial_solution.
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "bfgs_minimizer.hpp"
#include "rave/sdk/losses.hpp"
#include "rave/sdk/model_robust.hpp"
#include "rave/sdk/plugin.hpp"
#include "rave/sdk/robust.hpp"

namespace {

using rave::sdk::ConfigReader;
using rave::sdk::Range;

// H0 of the BFGS iteration. `loss`: the inverse Hessian of F at the start (Newton's first
// step; the IRLS matrix where the Hessian of a non-convex loss is not positive definite), so
// that from a warm start the iteration is superlinear at once (radar3 after RANSAC: 4.0
// iterations per scan against 6.6 with `identity`, the textbook identity rescaled after the
// first step, N&W eq. 6.20).
enum class InitialHessian { loss, identity };

struct BfgsSolverOptions {
  rave::sdk::LossSpec loss{rave::sdk::LossKind::cauchy, 0.1, 1.0};
  rave::sdk::WeightMode weights = rave::sdk::WeightMode::none;
  InitialHessian initial_hessian = InitialHessian::loss;
  rave::bfgs::BfgsOptions minimizer;
};

// The inverse of the leading dims x dims block of h when it is safely positive definite
// (condition number below 1e12), else nothing.
std::optional<Eigen::MatrixXd> inverse_if_positive_definite(const Eigen::Matrix3d& h, int dims) {
  const auto [lo, hi] = rave::sdk::eigenvalue_range(h, dims);
  if (!(lo > 0.0) || !(hi / lo < 1e12)) return std::nullopt;
  return Eigen::MatrixXd(rave::sdk::observable_inverse(h, dims).topLeftCorner(dims, dims));
}

// c1 < c2 (Nocedal & Wright eq. 3.7): the one rule between two keys.
void validate(const BfgsSolverOptions& o) {
  const rave::bfgs::LineSearchOptions& l = o.minimizer.line_search;
  if (!(l.sufficient_decrease < l.curvature)) {
    throw std::invalid_argument(
        "keys 'wolfe_sufficient_decrease' and 'wolfe_curvature': "
        "expected 0 < wolfe_sufficient_decrease < wolfe_curvature "
        "< 1 (Nocedal & Wright eq. 3.7)");
  }
}

using rave::bfgs::BfgsOptions;
using rave::bfgs::LineSearchOptions;
using rave::sdk::path;

const rave::sdk::OptionTable<BfgsSolverOptions> kBfgsOptions{
    rave::sdk::join(
        rave::sdk::loss_options(&BfgsSolverOptions::loss, &BfgsSolverOptions::weights),
        {
            rave::sdk::choice(
                "initial_hessian", &BfgsSolverOptions::initial_hessian,
                {{"loss", InitialHessian::loss}, {"identity", InitialHessian::identity}},
                "H0 of BFGS: \"loss\" (inverse Hessian of the loss at the start, the "
                "IRLS matrix where that is not positive definite) or \"identity\" "
                "(rescaled, N&W eq. 6.20)."),
            rave::sdk::option("max_iterations",
                              path(&BfgsSolverOptions::minimizer, &BfgsOptions::max_iterations),
                              Range::between(1, 100000), "Most BFGS iterations; 1 to 100000."),
            rave::sdk::option("gradient_tolerance",
                              path(&BfgsSolverOptions::minimizer, &BfgsOptions::gradient_tolerance),
                              Range::at_least(0.0),
                              "Stop when the gradient's largest component is at most this; >= 0."),
            rave::sdk::option("function_tolerance",
                              path(&BfgsSolverOptions::minimizer, &BfgsOptions::function_tolerance),
                              Range::at_least(0.0),
                              "Stop when the cost changes by at most this fraction; >= 0."),
            rave::sdk::option(
                "parameter_tolerance",
                path(&BfgsSolverOptions::minimizer, &BfgsOptions::parameter_tolerance),
                Range::at_least(0.0),
                "Stop when the step is at most this fraction of the velocity "
                "[m/s]; >= 0."),
            rave::sdk::option("wolfe_sufficient_decrease",
                              path(&BfgsSolverOptions::minimizer, &BfgsOptions::line_search,
                                   &LineSearchOptions::sufficient_decrease),
                              Range{0.0, 0.5, true, true},
                              "c1 of the Wolfe conditions; 0 < c1 < 0.5 and c1 < c2."),
            rave::sdk::option("wolfe_curvature",
                              path(&BfgsSolverOptions::minimizer, &BfgsOptions::line_search,
                                   &LineSearchOptions::curvature),
                              Range{0.0, 1.0, true, true},
                              "c2 of the strong Wolfe curvature condition; c1 < c2 < 1."),
        }),
    &validate};

rave_termination termination_of(rave::bfgs::BfgsStop stop) {
  switch (stop) {
    case rave::bfgs::BfgsStop::gradient:
    case rave::bfgs::BfgsStop::function:
    case rave::bfgs::BfgsStop::parameter:
      return RAVE_TERMINATION_CONVERGED;
    case rave::bfgs::BfgsStop::max_iterations:
      return RAVE_TERMINATION_MAX_ITERATIONS;
    case rave::bfgs::BfgsStop::line_search_failed:
      return RAVE_TERMINATION_NO_PROGRESS;
  }
  return RAVE_TERMINATION_UNKNOWN;
}

// The inverse of a model's n x n Hessian when it is safely positive definite, else nothing.
std::optional<Eigen::MatrixXd> inverse_if_positive_definite(const rave::sdk::SolutionMatrix& h) {
  const auto values = rave::sdk::symmetric_eigenvalues(h);
  if (!(values(0) > 0.0) || !(values(values.size() - 1) / values(0) < 1e12)) return std::nullopt;
  return Eigen::MatrixXd(rave::sdk::positive_definite_inverse(h));
}

class BfgsSolver final : public rave::sdk::Solver {
 public:
  static constexpr rave_capabilities capabilities = RAVE_CAPABILITY_LINEAR_MODEL;

  explicit BfgsSolver(ConfigReader& config) : options_(kBfgsOptions.read(config)) {}

  void solve(const rave::sdk::SolverCall& call, rave::sdk::SolverResult& result) override {
    if (call.has_model()) {
      solve_model(call, result);
      return;
    }
    const int dims = call.dimensions;
    const std::vector<double> w = rave::sdk::detection_weights(call, options_.weights);
    rave::sdk::require_observable(call.problem, dims, w);
    const rave::sdk::RobustObjective objective{call.problem, w, options_.loss, dims};
    const rave::bfgs::Objective f = [&](const Eigen::VectorXd& x, Eigen::VectorXd& gradient) {
      Eigen::Vector3d v = Eigen::Vector3d::Zero(), g;
      v.head(dims) = x;
      const double cost = objective.value_and_gradient(v, &g);
      gradient = g.head(dims);
      return cost;
    };
    const Eigen::VectorXd start = call.initial_velocity.head(dims);
    std::optional<Eigen::MatrixXd> h0;
    if (options_.initial_hessian == InitialHessian::loss) {
      const Eigen::Vector3d v0 = call.initial_velocity;
      h0 = inverse_if_positive_definite(objective.hessian(v0, false), dims);
      if (!h0) h0 = inverse_if_positive_definite(objective.hessian(v0, true), dims);
    }
    const rave::bfgs::BfgsSummary summary =
        rave::bfgs::minimize_bfgs(f, start, options_.minimizer, h0 ? &*h0 : nullptr);
    if (!summary.x.allFinite() || !std::isfinite(summary.cost)) {
      throw rave::sdk::Error(RAVE_STATUS_NOT_CONVERGED, "bfgs: the iterate became NaN or infinite");
    }
    result.velocity.setZero();
    result.velocity.head(dims) = summary.x;
    result.final_cost = summary.cost;  // F at summary.x, the last point the minimiser evaluated
    result.covariance =
        rave::sdk::robust_covariance(call.problem, dims, w, options_.loss, result.velocity);
    result.iterations = static_cast<uint32_t>(summary.iterations);
    result.termination = termination_of(summary.stop);
  }

 private:
  // The same minimisation over a linear model's n unknowns.
  void solve_model(const rave::sdk::SolverCall& call, rave::sdk::SolverResult& result) const {
    const std::vector<double> w = rave::sdk::detection_weights(call, options_.weights);
    rave::sdk::require_observable_model(call.problem, w);
    const rave::sdk::ModelObjective objective{call.problem, w, options_.loss};
    const rave::bfgs::Objective f = [&](const Eigen::VectorXd& x, Eigen::VectorXd& gradient) {
      rave::sdk::Solution g;
      const double cost = objective.value_and_gradient(x, &g);
      gradient = g;
      return cost;
    };
    std::optional<Eigen::MatrixXd> h0;
    if (options_.initial_hessian == InitialHessian::loss) {
      h0 = inverse_if_positive_definite(objective.hessian(call.initial_solution, false));
      if (!h0) h0 = inverse_if_positive_definite(objective.hessian(call.initial_solution, true));
    }
    const rave::bfgs::BfgsSummary summary = rave::bfgs::minimize_bfgs(
        f, Eigen::VectorXd(call.initial_solution), options_.minimizer, h0 ? &*h0 : nullptr);
    if (!summary.x.allFinite() || !std::isfinite(summary.cost)) {
      throw rave::sdk::Error(RAVE_STATUS_NOT_CONVERGED, "bfgs: the iterate became NaN or infinite");
    }
    result.solution = summary.x;
    result.final_cost = summary.cost;
    result.solution_covariance =
        rave::sdk::robust_covariance(call.problem, w, options_.loss, result.solution);
    result.iterations = static_cast<uint32_t>(summary.iterations);
    result.termination = termination_of(summary.stop);
  }

  BfgsSolverOptions options_;
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_solver<BfgsSolver>(
    "bfgs", "1.0.0", "Robust ego-velocity by BFGS with a strong-Wolfe line search", kBfgsOptions))
