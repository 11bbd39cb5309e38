// Broken on purpose: a solver that dies of SIGSEGV on its first scan.
// An isolated experiment must mark its cells crashed (SIGSEGV) and go on.
#include "crash.hpp"
#include "rave/sdk/plugin.hpp"

namespace {

class SegfaultingSolver final : public rave::sdk::Solver {
 public:
  explicit SegfaultingSolver(rave::sdk::ConfigReader&) {}
  void solve(const rave::sdk::SolverCall&, rave::sdk::SolverResult&) override {
    rave::test::die_of_sigsegv();
  }
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_solver<SegfaultingSolver>("broken_segfaults", "0.0.1",
                                                                  "segfaults on every scan"))
