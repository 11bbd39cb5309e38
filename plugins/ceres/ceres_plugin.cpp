// ceres - robust ego-velocity with Ceres Solver: one residual block per detection,
// e_i = doppler_i + r_i . v (Kellner et al., ITSC 2013, eq. 3), its loss w_i rho (losses.hpp,
// mapped exactly in ceres_losses.hpp), minimised by Levenberg-Marquardt (More, "The
// Levenberg-Marquardt algorithm: implementation and theory", 1978; Ceres' robust loss handling
// by Triggs et al., "Bundle adjustment - a modern synthesis", 1999, sec. 4.3) or, with
// minimizer = "line_search", Ceres' line-search BFGS with a Wolfe line search. Starts from the
// call's initial velocity. final_cost is sum_i w_i rho(e_i) of losses.hpp, which equals Ceres'
// own cost; the covariance is sdk::robust_covariance, shared with the other solvers. With a
// linear model (ABI 1.1) the residuals are its rows, e_i = b_i + a_i . x, over n unknowns.
#include <ceres/ceres.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "ceres_losses.hpp"
#include "rave/sdk/losses.hpp"
#include "rave/sdk/model_robust.hpp"
#include "rave/sdk/plugin.hpp"
#include "rave/sdk/robust.hpp"

namespace {

using rave::sdk::ConfigReader;
using rave::sdk::Range;

struct CeresSolverOptions {
  rave::sdk::LossSpec loss{rave::sdk::LossKind::cauchy, 0.1, 1.0};
  rave::sdk::WeightMode weights = rave::sdk::WeightMode::none;
  bool line_search = false;  // minimizer = "line_search" (BFGS) instead of "trust_region" (LM)
  int max_iterations = 100;
  double function_tolerance = 1e-12;   // Ceres: |cost change| / cost
  double gradient_tolerance = 1e-12;   // Ceres: |x - Proj(x - g)|_inf
  double parameter_tolerance = 1e-12;  // Ceres: |step| <= tol (|x| + tol)
};

const rave::sdk::OptionTable<CeresSolverOptions> kCeresOptions{rave::sdk::join(
    rave::sdk::loss_options(&CeresSolverOptions::loss, &CeresSolverOptions::weights),
    {
        rave::sdk::choice("minimizer", &CeresSolverOptions::line_search,
                          {{"trust_region", false}, {"line_search", true}},
                          "\"trust_region\" (Levenberg-Marquardt) or \"line_search\" (Ceres' BFGS "
                          "with a Wolfe line search)."),
        rave::sdk::option("max_iterations", &CeresSolverOptions::max_iterations,
                          Range::between(1, 100000), "Most iterations; 1 to 100000."),
        rave::sdk::option("function_tolerance", &CeresSolverOptions::function_tolerance,
                          Range::at_least(0.0), "Ceres' relative cost-change tolerance; >= 0."),
        rave::sdk::option("gradient_tolerance", &CeresSolverOptions::gradient_tolerance,
                          Range::at_least(0.0),
                          "Ceres' gradient tolerance (largest component); >= 0."),
        rave::sdk::option("parameter_tolerance", &CeresSolverOptions::parameter_tolerance,
                          Range::at_least(0.0), "Ceres' relative step tolerance; >= 0."),
    })};

// e = doppler + r . v with its Jacobian r (z column absent in 2-D), or a linear model's
// e = b + a . x with its Jacobian a: one row of `dims` unknowns.
class DopplerResidual final : public ceres::CostFunction {
 public:
  DopplerResidual(const rave::sdk::Solution& row, double doppler)
      : direction_(row), doppler_(doppler), dims_(static_cast<int>(row.size())) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(dims_);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* v = parameters[0];
    double e = doppler_;
    for (int k = 0; k < dims_; ++k) e += direction_(k) * v[k];
    residuals[0] = e;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      for (int k = 0; k < dims_; ++k) jacobians[0][k] = direction_(k);
    }
    return true;
  }

 private:
  rave::sdk::Solution direction_;
  double doppler_;
  int dims_;
};

class CeresSolver final : public rave::sdk::Solver {
 public:
  static constexpr rave_capabilities capabilities = RAVE_CAPABILITY_LINEAR_MODEL;

  explicit CeresSolver(ConfigReader& config) : options_(kCeresOptions.read(config)) {}

  void solve(const rave::sdk::SolverCall& call, rave::sdk::SolverResult& result) override {
    const rave::sdk::DopplerProblem& p = call.problem;
    const bool model = call.has_model();
    const int dims = call.unknowns();
    const std::vector<double> w = rave::sdk::detection_weights(call, options_.weights);
    if (model) {
      rave::sdk::require_observable_model(p, w);
    } else {
      rave::sdk::require_observable(p, dims, w);
    }

    // The problem owns the cost functions; the losses live here so that one loss object serves
    // every residual and each weight wraps it without copying.
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    const std::unique_ptr<ceres::LossFunction> base =
        rave::ceres_solver::make_ceres_loss(options_.loss);
    std::vector<std::unique_ptr<ceres::LossFunction>> scaled;
    double v[RAVE_MAX_UNKNOWNS] = {call.initial_velocity.x(), call.initial_velocity.y(),
                                   call.initial_velocity.z()};
    if (model) std::copy(call.initial_solution.begin(), call.initial_solution.end(), v);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (w[i] == 0.0) continue;
      ceres::LossFunction* loss = base.get();
      if (w[i] != 1.0) {
        scaled.push_back(
            std::make_unique<ceres::ScaledLoss>(base.get(), w[i], ceres::DO_NOT_TAKE_OWNERSHIP));
        loss = scaled.back().get();
      }
      const rave::sdk::Solution row =
          model ? p.row(i) : rave::sdk::Solution(p.direction(i).head(dims));
      problem.AddResidualBlock(new DopplerResidual(row, p.doppler[i]), loss, v);
    }

    ceres::Solver::Options solver_options;
    solver_options.minimizer_type = options_.line_search ? ceres::LINE_SEARCH : ceres::TRUST_REGION;
    solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    solver_options.line_search_direction_type = ceres::BFGS;
    solver_options.line_search_type = ceres::WOLFE;  // BFGS needs the Wolfe conditions
    solver_options.linear_solver_type = ceres::DENSE_QR;
    solver_options.max_num_iterations = options_.max_iterations;
    solver_options.function_tolerance = options_.function_tolerance;
    solver_options.gradient_tolerance = options_.gradient_tolerance;
    solver_options.parameter_tolerance = options_.parameter_tolerance;
    solver_options.num_threads = 1;
    solver_options.logging_type = ceres::SILENT;
    solver_options.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    if (!summary.IsSolutionUsable()) {
      throw rave::sdk::Error(RAVE_STATUS_NOT_CONVERGED, "ceres: " + summary.message);
    }
    if (model) {
      result.solution = Eigen::Map<const Eigen::VectorXd>(v, dims);
      result.final_cost = rave::sdk::robust_cost(p, w, options_.loss, result.solution);
      result.solution_covariance =
          rave::sdk::robust_covariance(p, w, options_.loss, result.solution);
    } else {
      result.velocity.setZero();
      for (int k = 0; k < dims; ++k) result.velocity(k) = v[k];
      result.final_cost = rave::sdk::robust_cost(p, w, options_.loss, result.velocity);
      result.covariance = rave::sdk::robust_covariance(p, dims, w, options_.loss, result.velocity);
    }
    result.iterations =
        static_cast<uint32_t>(summary.num_successful_steps + summary.num_unsuccessful_steps);
    result.termination = summary.termination_type == ceres::CONVERGENCE ? RAVE_TERMINATION_CONVERGED
                         : summary.termination_type == ceres::NO_CONVERGENCE
                             ? RAVE_TERMINATION_MAX_ITERATIONS
                             : RAVE_TERMINATION_UNKNOWN;
  }

 private:
  CeresSolverOptions options_;
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_solver<CeresSolver>(
    "ceres", "1.0.0", "Robust ego-velocity with Ceres Solver (LM or line-search BFGS)",
    kCeresOptions))
