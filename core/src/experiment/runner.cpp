#include "rave/experiment/runner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <numeric>
#include <set>
#include <thread>

#include "rave/experiment/statistics.hpp"
#include "rave/io/estimates_csv.hpp"
#include "rave/pipeline/pipeline.hpp"
#include "rave/seconds_since.hpp"

namespace rave::experiment {

std::vector<Cell> cells_of(const Experiment& experiment) {
  std::set<Cell> wanted;
  for (const TableSpec& table : experiment.tables) {
    for (std::size_t p : table.pipelines) {
      for (std::size_t s : table.sequences) {
        for (int i = 0; i < experiment.pipelines[p].seeds; ++i) {
          const auto index = static_cast<std::size_t>(i);
          const auto seed =
              experiment.seeded ? std::optional(run_seed(experiment, index)) : std::nullopt;
          wanted.insert({p, s, index, seed});
        }
      }
    }
  }
  return {wanted.begin(), wanted.end()};
}

LoadedSequence load_sequence(const SequenceSpec& sequence) {
  LoadedSequence loaded;
  const auto source = io::open_source(sequence.path, sequence.options);
  loaded.scans = io::read_all(*source);
  if (const auto* truth = source->truth()) {
    loaded.truth = *truth;
    loaded.has_truth = true;
  }
  loaded.notes = source->notes();
  loaded.oracle = oracle_estimates(loaded.scans);
  return loaded;
}

const char* outcome_name(CellOutcome outcome) {
  switch (outcome) {
    case CellOutcome::ok:
      return "ok";
    case CellOutcome::failed:
      return "failed";
    case CellOutcome::crashed:
      return "crashed";
    case CellOutcome::timeout:
      return "timeout";
  }
  return "?";
}

std::string cell_key(const Experiment& experiment, const Cell& cell) {
  return file_name(experiment.pipelines[cell.pipeline].name) + "__" +
         file_name(experiment.sequences[cell.sequence].name) +
         (experiment.seeded ? "__seed" + std::to_string(cell.seed_index) : "");
}

std::string estimates_file_of(const Experiment& experiment, const Cell& cell) {
  return "estimates/" + cell_key(experiment, cell) + ".csv";
}

CellResult run_cell(const Cell& cell, const CellInput& input) {
  const auto start = std::chrono::steady_clock::now();
  Config config = input.experiment.pipelines[cell.pipeline].config;
  if (cell.seed) config.pipeline.seed = *cell.seed;
  Pipeline pipeline(config, input.registry);
  const io::EstimateColumns columns{false};
  CellResult r;
  r.cell = cell;
  r.estimates_csv = io::estimates_header(columns);
  const SequenceRun run =
      run_sequence(pipeline, input.sequence.scans, input.sequence.truth_or_null(),
                   [&](const Scan&, const ScanEstimate& e) {
                     r.estimates_csv += io::format_estimate(e, columns);
                   });
  r.scans = run.scans;
  r.detections = run.detections;
  r.has_truth = run.has_truth;
  r.score = run.score;
  r.timing = summarize_times(run.runtimes_us);
  r.inliers = run.inliers;
  r.estimates_file = estimates_file_of(input.experiment, cell);
  score_scans(r, run, input.sequence);
  r.wall_seconds = seconds_since(start);
  return r;
}

void parallel_for(std::size_t n, int threads, const std::function<void(std::size_t)>& fn) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        fn(i);
      } catch (...) {
        const std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

std::vector<std::size_t> longest_first(const std::vector<Cell>& cells,
                                       const std::vector<LoadedSequence>& sequences) {
  std::vector<std::size_t> order(cells.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return sequences[cells[a].sequence].scans.size() > sequences[cells[b].sequence].scans.size();
  });
  return order;
}

CellResult run_cell_or_fail(const Cell& cell, const CellInput& input) {
  try {
    return run_cell(cell, input);
  } catch (const std::exception& e) {
    CellResult failed;
    failed.cell = cell;
    failed.outcome = CellOutcome::failed;
    failed.outcome_detail = e.what();
    return failed;
  }
}

std::vector<CellResult> run_cells(const std::vector<Cell>& cells, const Experiment& experiment,
                                  const std::vector<LoadedSequence>& sequences,
                                  const PluginRegistry& registry, int threads,
                                  const CellDone& on_done) {
  const std::vector<std::size_t> order = longest_first(cells, sequences);
  std::vector<CellResult> results(cells.size());
  std::size_t done = 0;
  std::mutex done_mutex;
  parallel_for(order.size(), threads, [&](std::size_t i) {
    const Cell& cell = cells[order[i]];
    CellResult& result = results[order[i]];
    result = run_cell_or_fail(cell, {experiment, sequences[cell.sequence], registry});
    const std::lock_guard lock(done_mutex);
    ++done;
    if (on_done) on_done(result, done, cells.size());
  });
  return results;
}

void load_plugins(const Experiment& experiment, PluginRegistry& registry) {
  std::vector<std::filesystem::path> search;
  for (const PipelineSpec& p : experiment.pipelines) {
    for (const auto& entry : PluginRegistry::search_path(&p.config)) {
      if (std::find(search.begin(), search.end(), entry) == search.end()) search.push_back(entry);
    }
  }
  registry.load_path(search);
}

}  // namespace rave::experiment
