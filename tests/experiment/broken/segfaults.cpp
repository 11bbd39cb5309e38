// Broken on purpose: a solver that writes through a null pointer on its first scan (SIGSEGV).
// An isolated experiment must mark its cells crashed (SIGSEGV) and go on.
#include "rave/sdk/plugin.hpp"

namespace {

// volatile: the compiler cannot see that it is null, so the store is really made.
int* volatile target = nullptr;

class SegfaultingSolver final : public rave::sdk::Solver {
 public:
  explicit SegfaultingSolver(rave::sdk::ConfigReader&) {}
  void solve(const rave::sdk::SolverCall&, rave::sdk::SolverResult&) override { *target = 1; }
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_solver<SegfaultingSolver>("broken_segfaults", "0.0.1",
                                                                  "segfaults on every scan"))
