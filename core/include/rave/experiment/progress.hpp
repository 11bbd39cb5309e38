// rave/experiment/progress.hpp - what a running experiment tells its user on stderr.
//
// On a terminal: one line, rewritten as each cell ends, with done/total, the elapsed time and an
// estimate of the time left; elsewhere (a log, a Slurm job's output): one line per cell. The
// estimate weighs each cell by its sequence's number of scans (a long sequence takes longer) and
// leaves out the cells a resumed run reused. At the end, always, one summary line and one line
// per cell that failed, crashed or timed out.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include "rave/experiment/runner.hpp"
#include "rave/experiment/schema.hpp"

namespace rave::experiment {

class Progress {
 public:
  // `work` = the sum over the cells to run of their sequence's scans (0: unknown).
  Progress(std::FILE* out, bool terminal, std::size_t total, std::size_t work);

  // A cell taken from an earlier run (--resume); counts as done, not in the rate.
  void reused(std::size_t count);
  // A cell has ended; `work` = its sequence's scans.
  void finished(const Experiment& experiment, const CellResult& result, std::size_t work);
  // "[12/40] 3.1 s elapsed, about 7.0 s left"; the estimate once some work is done.
  std::string status_text() const;
  // The summary of `results` (in any order): counts per outcome and the cells not ok.
  void summary(const Experiment& experiment, const std::vector<CellResult>& results) const;

 private:
  double elapsed() const;

  std::FILE* out_;
  bool terminal_;
  std::size_t total_, work_total_, done_ = 0, reused_ = 0, work_done_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// "ransac_ls x radar3" (and what cell_key() adds later).
std::string cell_title(const Experiment& experiment, const Cell& cell);

}  // namespace rave::experiment
