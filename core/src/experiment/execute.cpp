#include "rave/experiment/execute.hpp"

#include <algorithm>
#include <chrono>
#include <set>

#include "rave/error.hpp"
#include "rave/experiment/fingerprint.hpp"
#include "rave/experiment/isolated_cells.hpp"
#include "rave/experiment/reports.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/pipeline/pipeline.hpp"
#include "rave/seconds_since.hpp"

namespace rave::experiment {

namespace {

// The state of one execute() call.
struct Run {
  const Experiment& experiment;
  const ExecuteOptions& options;
  CellStore store;
  const PluginRegistry& registry;
  Fingerprints prints;
  std::vector<bool> isolated;             // per pipeline
  std::vector<Cell> cells;                // the shard's
  std::vector<LoadedSequence> sequences;  // per Experiment::sequences
  std::vector<bool> loaded;               // per Experiment::sequences
  std::vector<std::string> hashes;        // per cell
  std::vector<CellResult> results;        // per cell
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();

  Run(const Experiment& e, const PluginRegistry& r, const ExecuteOptions& o)
      : experiment(e), options(o), store(o.out_dir), registry(r) {}
  IsolationOptions isolation() const { return {options.threads, experiment.cell_timeout_s}; }
};

bool is_bundled(const std::filesystem::path& library) {
  const std::filesystem::path bundled = PluginRegistry::bundled_path();
  if (bundled.empty()) return false;
  std::error_code error;
  return std::filesystem::weakly_canonical(library, error).parent_path() ==
         std::filesystem::weakly_canonical(bundled, error);
}

// Builds every pipeline once, so that a bad plugin option fails before any data is read; an
// isolated pipeline's plugins are built in a child process.
void check_pipelines(Run& run) {
  std::vector<std::size_t> isolated;
  for (std::size_t p = 0; p < run.experiment.pipelines.size(); ++p) {
    if (run.isolated[p]) {
      isolated.push_back(p);
    } else {
      check_pipeline(run.experiment.pipelines[p], run.registry);
    }
  }
  std::string errors;
  run_in_children(
      isolated.size(), run.isolation(),
      [&](std::size_t k) { check_pipeline(run.experiment.pipelines[isolated[k]], run.registry); },
      [&](std::size_t, const ChildOutcome& outcome) {
        if (outcome.outcome == CellOutcome::failed)
          errors += (errors.empty() ? "" : "\n") + outcome.detail;
      });
  if (!errors.empty()) throw InputError(errors);
}

// The sequences the shard's cells read, and (for shard 1) those no table uses, so that a merge
// has every truth file a one-process run writes.
std::vector<std::size_t> sequences_to_read(const Run& run) {
  std::set<std::size_t> wanted;
  for (const Cell& c : run.cells) wanted.insert(c.sequence);
  if (run.options.shard.index == 1) {
    std::set<std::size_t> used;
    for (const Cell& c : cells_of(run.experiment)) used.insert(c.sequence);
    for (std::size_t s = 0; s < run.experiment.sequences.size(); ++s) {
      if (used.count(s) == 0) wanted.insert(s);
    }
  }
  return {wanted.begin(), wanted.end()};
}

// Reads the sequences (in parallel), reports the readers' notes, writes each truth file.
void load_needed_sequences(Run& run) {
  const std::vector<std::size_t> wanted = sequences_to_read(run);
  const Experiment& ex = run.experiment;
  run.sequences.resize(ex.sequences.size());
  run.loaded.assign(ex.sequences.size(), false);
  parallel_for(wanted.size(), run.options.threads, [&](std::size_t k) {
    const std::size_t s = wanted[k];
    try {
      run.sequences[s] = load_sequence(ex.sequences[s]);
    } catch (const InputError& e) {  // which of the experiment's sequences, not only its path
      throw InputError("sequence '" + ex.sequences[s].name + "': " + e.what());
    }
    run.prints.sequences[s] = sequence_fingerprint(ex.sequences[s], run.sequences[s]);
  });
  for (std::size_t s : wanted) {
    run.loaded[s] = true;
    const char* name = ex.sequences[s].name.c_str();
    for (const std::string& note : run.sequences[s].notes) {
      std::fprintf(run.options.log, "rave experiment: %s: %s\n", name, note.c_str());
    }
    if (!run.sequences[s].has_truth) {
      std::fprintf(run.options.log,
                   "rave experiment: %s: no ground truth; only timing is reported\n", name);
      continue;
    }
    write_file(run.store.dir() / "truth" / (file_name(ex.sequences[s].name) + ".csv"),
               io::format_truth_csv(run.sequences[s].truth));
  }
}

void save_manifest(const Run& run, bool complete) {
  ShardManifest m;
  m.source = run.options.source;
  m.fingerprint = experiment_fingerprint(run.experiment, run.prints);
  m.shard = run.options.shard;
  m.threads = run.options.threads;
  m.complete = complete;
  m.wall_seconds = seconds_since(run.start);
  for (std::size_t s = 0; s < run.loaded.size(); ++s) {
    if (run.loaded[s]) m.sequences.push_back({s, run.sequences[s].has_truth});
  }
  run.store.save_manifest(m);
}

// Positions of the cells whose stored record can be reused; their results are filled in.
std::set<std::size_t> reuse_finished(Run& run) {
  std::set<std::size_t> reused;
  if (!run.options.resume) return reused;
  for (std::size_t i = 0; i < run.cells.size(); ++i) {
    const auto stored = run.store.load(run.experiment, run.cells[i]);
    if (!stored || stored->hash != run.hashes[i] || stored->result.outcome != CellOutcome::ok) {
      continue;
    }
    std::error_code error;
    if (!std::filesystem::is_regular_file(run.store.dir() / stored->result.estimates_file, error)) {
      continue;
    }
    run.results[i] = stored->result;
    reused.insert(i);
  }
  return reused;
}

CellResult unfinished(const Cell& cell, const ChildOutcome& outcome) {
  CellResult r;
  r.cell = cell;
  r.outcome = outcome.outcome;
  r.outcome_detail = outcome.detail;
  return r;
}

void run_here(Run& run, const std::vector<std::size_t>& positions, Progress& progress) {
  std::vector<Cell> cells;
  for (std::size_t i : positions) cells.push_back(run.cells[i]);
  const auto done = [&](CellResult& r, std::size_t, std::size_t) {
    const auto at = std::find(run.cells.begin(), run.cells.end(), r.cell) - run.cells.begin();
    run.store.save(run.experiment, r, run.hashes[static_cast<std::size_t>(at)]);
    progress.finished(run.experiment, r, run.sequences[r.cell.sequence].scans.size());
  };
  std::vector<CellResult> results =
      run_cells(cells, run.experiment, run.sequences, run.registry, run.options.threads, done);
  for (std::size_t k = 0; k < positions.size(); ++k)
    run.results[positions[k]] = std::move(results[k]);
}

// The parent's side of an isolated cell that has ended: its record, or a record of why not.
CellResult collect(Run& run, std::size_t i, const ChildOutcome& outcome) {
  const Cell& cell = run.cells[i];
  if (outcome.outcome == CellOutcome::ok) {
    auto stored = run.store.load(run.experiment, cell);
    if (stored && stored->hash == run.hashes[i]) return std::move(stored->result);
    CellResult lost = unfinished(cell, {CellOutcome::failed, "its process ended without a record"});
    run.store.save(run.experiment, lost, run.hashes[i]);
    return lost;
  }
  CellResult r = unfinished(cell, outcome);
  run.store.save(run.experiment, r, run.hashes[i]);
  return r;
}

void run_isolated(Run& run, const std::vector<std::size_t>& positions, Progress& progress) {
  std::vector<Cell> cells;
  for (std::size_t i : positions) cells.push_back(run.cells[i]);
  const std::vector<std::size_t> order = longest_first(cells, run.sequences);
  run_in_children(
      order.size(), run.isolation(),
      [&](std::size_t k) {  // in the child
        const std::size_t i = positions[order[k]];
        const Cell& cell = run.cells[i];
        CellResult r = run_cell(cell, {run.experiment, run.sequences[cell.sequence], run.registry});
        run.store.save(run.experiment, r, run.hashes[i]);
      },
      [&](std::size_t k, const ChildOutcome& outcome) {
        const std::size_t i = positions[order[k]];
        run.results[i] = collect(run, i, outcome);
        progress.finished(run.experiment, run.results[i],
                          run.sequences[run.cells[i].sequence].scans.size());
      });
}

}  // namespace

bool needs_isolation(const Experiment& experiment, const PipelineSpec& pipeline,
                     const PluginRegistry& registry) {
  if (experiment.isolate) return true;
  const PipelineOptions& o = pipeline.config.pipeline;
  return !is_bundled(registry.find(o.rejector.id, RAVE_PLUGIN_KIND_OUTLIER_REJECTOR).library) ||
         !is_bundled(registry.find(o.solver.id, RAVE_PLUGIN_KIND_SOLVER).library);
}

ExecuteResult execute(const Experiment& experiment, const PluginRegistry& registry,
                      const ExecuteOptions& options) {
  Run run(experiment, registry, options);
  run.store.create_folders();
  for (const PipelineSpec& p : experiment.pipelines) {
    run.isolated.push_back(needs_isolation(experiment, p, run.registry));
  }
  check_pipelines(run);
  run.prints = experiment_fingerprints(experiment, run.registry);
  run.cells = cells_of_shard(experiment, cells_of(experiment), options.shard);
  load_needed_sequences(run);
  save_manifest(run, false);
  for (const Cell& c : run.cells) run.hashes.push_back(cell_hash(experiment, run.prints, c));
  run.results.resize(run.cells.size());

  const std::set<std::size_t> reused = reuse_finished(run);
  std::vector<std::size_t> here, isolated;
  std::size_t work = 0;
  for (std::size_t i = 0; i < run.cells.size(); ++i) {
    if (reused.count(i) != 0) continue;
    (run.isolated[run.cells[i].pipeline] ? isolated : here).push_back(i);
    work += run.sequences[run.cells[i].sequence].scans.size();
  }
  Progress progress(options.log, options.terminal, run.cells.size(), work);
  progress.reused(reused.size());
  run_here(run, here, progress);  // first, so that no worker thread runs while children fork
  run_isolated(run, isolated, progress);
  progress.summary(experiment, run.results);
  save_manifest(run, true);

  ExecuteResult result;
  result.cells = std::move(run.results);
  for (std::size_t s = 0; s < run.loaded.size(); ++s) {
    result.sequence_has_truth.push_back(run.loaded[s] && run.sequences[s].has_truth);
  }
  result.reused = reused.size();
  result.computed = here.size() + isolated.size();
  return result;
}

}  // namespace rave::experiment
