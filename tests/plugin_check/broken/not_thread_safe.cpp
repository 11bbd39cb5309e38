// Broken on purpose: least squares through a static scratch buffer shared by every instance, so
// two instances running at once on two threads read each other's Doppler values.
// plugin-check must fail `thread-safety`.
#include <cstddef>

#include "rave/sdk/plugin.hpp"

namespace {

// The shared state (volatile so that the compiler keeps every store and load of it, as a real
// cache would).
constexpr std::size_t kCapacity = 4096;
volatile double g_scratch[kCapacity];

class SharedScratchSolver final : public rave::sdk::Solver {
 public:
  explicit SharedScratchSolver(rave::sdk::ConfigReader&) {}
  void solve(const rave::sdk::SolverCall& call, rave::sdk::SolverResult& result) override {
    const rave::sdk::DopplerProblem& p = call.problem;
    if (p.size() > kCapacity)
      throw rave::sdk::Error(RAVE_STATUS_INVALID_ARGUMENT, "scan too large");
    for (std::size_t i = 0; i < p.size(); ++i) g_scratch[i] = p.doppler[i];
    rave::sdk::NormalEquations ne;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!call.used(i)) continue;
      const Eigen::Vector3d r = p.direction(i);
      ne.hth += r * r.transpose();
      ne.htb += -g_scratch[i] * r;
      ++ne.count;
    }
    const auto v = rave::sdk::solve_normal_equations(ne, call.dimensions);
    if (!v) throw rave::sdk::Error(RAVE_STATUS_DEGENERATE, "degenerate geometry");
    double sum = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!call.used(i)) continue;
      const double e = p.residual(i, *v);
      sum += e * e;
    }
    result.velocity = *v;
    result.covariance = rave::sdk::least_squares_covariance(ne, call.dimensions, sum);
    result.final_cost = 0.5 * sum;
    result.termination = RAVE_TERMINATION_CLOSED_FORM;
  }
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_solver<SharedScratchSolver>(
    "broken_shared_scratch", "0.0.1", "least squares through a static buffer shared by instances"))
