#include "rave/experiment/progress.hpp"

#include "rave/io/number_format.hpp"
#include "rave/seconds_since.hpp"

namespace rave::experiment {

namespace {

std::string seconds(double s) { return io::format_number(s, "%.1f", io::Medium::text) + " s"; }

}  // namespace

std::string cell_title(const Experiment& experiment, const Cell& cell) {
  return experiment.pipelines[cell.pipeline].name + " x " +
         experiment.sequences[cell.sequence].name;
}

Progress::Progress(std::FILE* out, bool terminal, std::size_t total, std::size_t work)
    : out_(out), terminal_(terminal), total_(total), work_total_(work) {}

double Progress::elapsed() const { return seconds_since(start_); }

void Progress::reused(std::size_t count) {
  done_ += count;
  reused_ += count;
  if (count > 0) {
    std::fprintf(out_, "rave experiment: %zu of %zu cells reused from the earlier run (--resume)\n",
                 count, total_);
  }
}

std::string Progress::status_text() const {
  std::string text = "[" + std::to_string(done_) + "/" + std::to_string(total_) + "] " +
                     seconds(elapsed()) + " elapsed";
  if (done_ < total_ && work_done_ > 0 && work_total_ >= work_done_) {
    const double left =
        elapsed() * static_cast<double>(work_total_ - work_done_) / static_cast<double>(work_done_);
    text += ", about " + seconds(left) + " left";
  }
  return text;
}

void Progress::finished(const Experiment& experiment, const CellResult& result, std::size_t work) {
  ++done_;
  work_done_ += work;
  std::string line = status_text() + "  " + cell_title(experiment, result.cell);
  if (result.outcome != CellOutcome::ok) {
    line += std::string(" ") + outcome_name(result.outcome) + " (" + result.outcome_detail + ")";
  }
  // On a terminal the line is rewritten in place (\r, erase to the end) until the last cell.
  std::fprintf(out_, "%srave experiment: %s%s", terminal_ ? "\r\033[K" : "", line.c_str(),
               terminal_ && done_ < total_ ? "" : "\n");
  std::fflush(out_);
}

void Progress::summary(const Experiment& experiment, const std::vector<CellResult>& results) const {
  std::size_t counts[4] = {0, 0, 0, 0};
  for (const CellResult& r : results) ++counts[static_cast<int>(r.outcome)];
  const std::string reused = reused_ > 0 ? " (" + std::to_string(reused_) + " reused)" : "";
  std::fprintf(out_,
               "rave experiment: %zu cells: %zu ok%s, %zu failed, %zu crashed, %zu timed out\n",
               results.size(), counts[0], reused.c_str(), counts[1], counts[2], counts[3]);
  for (const CellResult& r : results) {
    if (r.outcome == CellOutcome::ok) continue;
    std::fprintf(out_, "rave experiment:   %s %s: %s\n", outcome_name(r.outcome),
                 cell_title(experiment, r.cell).c_str(), r.outcome_detail.c_str());
  }
}

}  // namespace rave::experiment
