// Broken on purpose: a solver that never returns (it sleeps, so that it does not take a core
// from the other tests while it waits to be killed). A cell time limit must end it.
#include <chrono>
#include <thread>

#include "rave/sdk/plugin.hpp"

namespace {

class LoopingSolver final : public rave::sdk::Solver {
 public:
  explicit LoopingSolver(rave::sdk::ConfigReader&) {}
  void solve(const rave::sdk::SolverCall&, rave::sdk::SolverResult&) override {
    for (;;) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_solver<LoopingSolver>("broken_loops", "0.0.1",
                                                              "never returns"))
