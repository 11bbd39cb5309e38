// nlopt - robust ego-velocity with NLopt (S. G. Johnson, The NLopt nonlinear-optimization
// package): minimises F(v) = sum_i w_i rho(e_i), e_i = doppler_i + r_i . v (Kellner et al.,
// ITSC 2013, eq. 3; rho from rave/sdk/losses.hpp) with
//   LD_LBFGS      limited-memory BFGS (Nocedal, Math. Comp. 35, 1980; Liu & Nocedal 1989),
//   LD_SLSQP      sequential quadratic programming (Kraft, DFVLR-FB 88-28, 1988),
//   LN_BOBYQA     derivative-free quadratic models (Powell, Cambridge NA2009/06),
//   LN_NELDERMEAD the simplex method (Nelder & Mead, Comput. J. 7, 1965).
// The gradient-based ones get the analytic gradient of sdk::RobustObjective. Starts from the
// call's initial velocity; the covariance is sdk::robust_covariance, shared by all solvers.
// With a linear model (ABI 1.1) the same over its n unknowns (rave/sdk/model_robust.hpp),
// starting from the call's initial_solution.
#include <nlopt.h>

#include <algorithm>
#include <string>
#include <vector>

#include "rave/sdk/losses.hpp"
#include "rave/sdk/model_robust.hpp"
#include "rave/sdk/plugin.hpp"
#include "rave/sdk/robust.hpp"

namespace {

using rave::sdk::ConfigReader;
using rave::sdk::Range;

struct NloptSolverOptions {
  rave::sdk::LossSpec loss{rave::sdk::LossKind::cauchy, 0.1, 1.0};
  rave::sdk::WeightMode weights = rave::sdk::WeightMode::none;
  nlopt_algorithm algorithm = NLOPT_LD_LBFGS;
  double function_tolerance = 1e-14;   // nlopt ftol_rel
  double parameter_tolerance = 1e-12;  // nlopt xtol_rel
  int max_evaluations = 2000;
  double initial_step = 0.5;  // [m/s], the first simplex / trust region of the derivative-free
};

const rave::sdk::OptionTable<NloptSolverOptions> kNloptOptions{rave::sdk::join(
    rave::sdk::loss_options(&NloptSolverOptions::loss, &NloptSolverOptions::weights),
    {
        rave::sdk::choice("algorithm", &NloptSolverOptions::algorithm,
                          {{"LD_LBFGS", NLOPT_LD_LBFGS},
                           {"LD_SLSQP", NLOPT_LD_SLSQP},
                           {"LN_BOBYQA", NLOPT_LN_BOBYQA},
                           {"LN_NELDERMEAD", NLOPT_LN_NELDERMEAD}},
                          "NLopt algorithm: LD_LBFGS, LD_SLSQP (with gradient), LN_BOBYQA or "
                          "LN_NELDERMEAD (derivative-free)."),
        rave::sdk::option("function_tolerance", &NloptSolverOptions::function_tolerance,
                          Range::at_least(0.0),
                          "NLopt ftol_rel: stop when the cost changes by at most this fraction; "
                          ">= 0."),
        rave::sdk::option("parameter_tolerance", &NloptSolverOptions::parameter_tolerance,
                          Range::at_least(0.0),
                          "NLopt xtol_rel: stop when the step is at most this fraction of the "
                          "velocity; >= 0."),
        rave::sdk::option("max_evaluations", &NloptSolverOptions::max_evaluations,
                          Range::between(1, 10000000),
                          "Most objective evaluations; 1 to 10000000."),
        rave::sdk::option("initial_step", &NloptSolverOptions::initial_step,
                          Range::greater_than(0.0),
                          "First step of the derivative-free algorithms [m/s]; > 0."),
    })};

struct ObjectiveContext {
  const rave::sdk::RobustObjective* objective;  // the Doppler model, or
  const rave::sdk::ModelObjective* model;       // a linear model (ABI 1.1)
};

double nlopt_objective(unsigned n, const double* x, double* gradient, void* data) {
  const auto* context = static_cast<const ObjectiveContext*>(data);
  if (context->model != nullptr) {
    const rave::sdk::Solution at = Eigen::Map<const Eigen::VectorXd>(x, n);
    rave::sdk::Solution g;
    const double cost = context->model->value_and_gradient(at, gradient != nullptr ? &g : nullptr);
    if (gradient != nullptr) std::copy(g.begin(), g.end(), gradient);
    return cost;
  }
  Eigen::Vector3d v = Eigen::Vector3d::Zero(), g;
  for (unsigned k = 0; k < n; ++k) v(k) = x[k];
  const double cost = context->objective->value_and_gradient(v, gradient != nullptr ? &g : nullptr);
  if (gradient != nullptr) {
    for (unsigned k = 0; k < n; ++k) gradient[k] = g(k);
  }
  return cost;
}

// An nlopt_opt that is destroyed on every path, exceptions included.
struct NloptHandle {
  nlopt_opt opt;
  NloptHandle(nlopt_algorithm a, unsigned n) : opt(nlopt_create(a, n)) {}
  ~NloptHandle() { nlopt_destroy(opt); }
  NloptHandle(const NloptHandle&) = delete;
  NloptHandle& operator=(const NloptHandle&) = delete;
};

class NloptSolver final : public rave::sdk::Solver {
 public:
  static constexpr rave_capabilities capabilities = RAVE_CAPABILITY_LINEAR_MODEL;

  explicit NloptSolver(ConfigReader& config) : options_(kNloptOptions.read(config)) {}

  void solve(const rave::sdk::SolverCall& call, rave::sdk::SolverResult& result) override {
    const rave::sdk::DopplerProblem& p = call.problem;
    const int dims = call.dimensions;
    const std::vector<double> w = rave::sdk::detection_weights(call, options_.weights);
    if (call.has_model()) {
      rave::sdk::require_observable_model(p, w);
      const rave::sdk::ModelObjective objective{p, w, options_.loss};
      double x[RAVE_MAX_UNKNOWNS] = {};
      std::copy(call.initial_solution.begin(), call.initial_solution.end(), x);
      const nlopt_result code = minimize({nullptr, &objective}, call.unknowns(), x);
      result.solution = Eigen::Map<const Eigen::VectorXd>(x, call.unknowns());
      if (!result.solution.allFinite()) {
        throw rave::sdk::Error(RAVE_STATUS_NOT_CONVERGED, "nlopt: the solution is NaN or infinite");
      }
      result.final_cost = rave::sdk::robust_cost(p, w, options_.loss, result.solution);
      result.solution_covariance =
          rave::sdk::robust_covariance(p, w, options_.loss, result.solution);
      result.iterations = evaluations_;
      result.termination = termination_of(code);
      return;
    }
    rave::sdk::require_observable(p, dims, w);
    const rave::sdk::RobustObjective objective{p, w, options_.loss, dims};
    double x[3] = {call.initial_velocity.x(), call.initial_velocity.y(), call.initial_velocity.z()};
    const nlopt_result code = minimize({&objective, nullptr}, dims, x);
    result.velocity.setZero();
    for (int k = 0; k < dims; ++k) result.velocity(k) = x[k];
    if (!result.velocity.allFinite()) {
      throw rave::sdk::Error(RAVE_STATUS_NOT_CONVERGED, "nlopt: the solution is NaN or infinite");
    }
    result.final_cost = rave::sdk::robust_cost(p, w, options_.loss, result.velocity);
    result.covariance = rave::sdk::robust_covariance(p, dims, w, options_.loss, result.velocity);
    result.iterations = evaluations_;
    result.termination = termination_of(code);
  }

 private:
  // Minimises the context's objective over `unknowns` values from x (written with the result);
  // keeps the evaluation count. Throws NOT_CONVERGED for a failure code.
  nlopt_result minimize(ObjectiveContext context, int unknowns, double* x) {
    const NloptHandle handle(options_.algorithm, static_cast<unsigned>(unknowns));
    if (handle.opt == nullptr)
      throw rave::sdk::Error(RAVE_STATUS_INTERNAL_ERROR, "nlopt_create failed");
    nlopt_set_min_objective(handle.opt, &nlopt_objective, &context);
    nlopt_set_ftol_rel(handle.opt, options_.function_tolerance);
    nlopt_set_xtol_rel(handle.opt, options_.parameter_tolerance);
    nlopt_set_maxeval(handle.opt, options_.max_evaluations);
    double steps[RAVE_MAX_UNKNOWNS];
    std::fill(std::begin(steps), std::end(steps), options_.initial_step);
    nlopt_set_initial_step(handle.opt, steps);
    double cost = 0.0;
    const nlopt_result code = nlopt_optimize(handle.opt, x, &cost);
    evaluations_ = static_cast<uint32_t>(nlopt_get_numevals(handle.opt));
    // ROUNDOFF_LIMITED still leaves the best point found in x: at tight tolerances it is the
    // normal end of L-BFGS, not a failure.
    if (code < 0 && code != NLOPT_ROUNDOFF_LIMITED) {
      throw rave::sdk::Error(RAVE_STATUS_NOT_CONVERGED,
                             std::string("nlopt: ") + nlopt_result_to_string(code));
    }
    return code;
  }

  static rave_termination termination_of(nlopt_result code) {
    return code == NLOPT_MAXEVAL_REACHED    ? RAVE_TERMINATION_MAX_ITERATIONS
           : code == NLOPT_ROUNDOFF_LIMITED ? RAVE_TERMINATION_NO_PROGRESS
                                            : RAVE_TERMINATION_CONVERGED;
  }

  NloptSolverOptions options_;
  uint32_t evaluations_ = 0;  // of the last minimize
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_solver<NloptSolver>(
    "nlopt", "1.0.0", "Robust ego-velocity with NLopt (L-BFGS, SLSQP, BOBYQA, Nelder-Mead)",
    kNloptOptions))
