// Broken on purpose: a solver that reports success with a NaN velocity and covariance.
// plugin-check must fail `finite-output` (and `accuracy`).
#include <cmath>

#include "rave/sdk/plugin.hpp"

namespace {

class NanSolver final : public rave::sdk::Solver {
 public:
  explicit NanSolver(rave::sdk::ConfigReader&) {}
  void solve(const rave::sdk::SolverCall&, rave::sdk::SolverResult& result) override {
    result.velocity.setConstant(NAN);
    result.covariance.setConstant(NAN);
    result.termination = RAVE_TERMINATION_CLOSED_FORM;
  }
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_solver<NanSolver>("broken_nan", "0.0.1",
                                                          "answers ok with a NaN velocity"))
