// Broken on purpose: a solver that calls abort() on its first scan (SIGABRT).
#include <cstdlib>

#include "rave/sdk/plugin.hpp"

namespace {

class AbortingSolver final : public rave::sdk::Solver {
 public:
  explicit AbortingSolver(rave::sdk::ConfigReader&) {}
  void solve(const rave::sdk::SolverCall&, rave::sdk::SolverResult&) override { std::abort(); }
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_solver<AbortingSolver>("broken_aborts", "0.0.1",
                                                               "aborts on every scan"))
