// rave/experiment/isolated_cells.hpp - jobs run in child processes, so that a plugin that
// segfaults, aborts or hangs costs its own cell and not the experiment.
//
// The jobs run in worker processes, fork()s of this process (the loaded plugins and sequences
// are inherited, nothing is read again), at most `processes` at a time. Each worker is fed two
// jobs at a time and takes job after job, so that isolation costs a fork per worker, not per job;
// when a worker dies (a signal, an exit) its running job is reported crashed (or failed), its
// queued job goes back to the queue and a new worker takes its place. A job that runs past
// `timeout_s` has its worker killed with SIGKILL. The parent forks only from this one thread,
// with no worker thread running, so that a child does not inherit a lock some other thread held.
// A job's result goes back through files it writes (rave/experiment/cell_store.hpp); the pipe to
// the parent carries only that the job ended, or the message of its exception.
//
// Jobs that share a worker share its memory: isolation guards the experiment against a plugin
// that crashes or hangs, not against one that corrupts memory without crashing.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "rave/experiment/runner.hpp"

namespace rave::experiment {

struct IsolationOptions {
  int processes = 1;
  double timeout_s = 0.0;  // 0: no limit
};

struct ChildOutcome {
  CellOutcome outcome = CellOutcome::ok;
  // failed: the job's exception message or the exit status; crashed: "SIGSEGV"; timeout: "5 s"
  std::string detail;
};

// Runs job(i) for i in [0, n) in child processes; `finished(i, outcome)` is called in the
// parent as each child ends (in the order they end). A job that throws ends its child with the
// message (failed); a child killed by a signal is crashed, one past the limit timeout.
void run_in_children(std::size_t n, const IsolationOptions& options,
                     const std::function<void(std::size_t)>& job,
                     const std::function<void(std::size_t, const ChildOutcome&)>& finished);

// "SIGSEGV" for SIGSEGV; "signal N" for one without a name.
std::string signal_name(int signal);

}  // namespace rave::experiment
