// rave experiment merge: the shard folders of one experiment into one folder with the tables of
// a one-process run. A shim over rave/experiment/merge.hpp.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "args.hpp"
#include "rave/experiment/merge.hpp"
#include "rave/experiment/progress.hpp"
#include "rave/experiment/reports.hpp"

namespace rave::cli {

namespace {

namespace ex = rave::experiment;

constexpr const char* kExperimentMergeUsage =
    "usage: rave experiment merge DIR... --out DIR\n"
    "\n"
    "Puts the output folders of `rave experiment FILE --shard I/N --out DIR` together: the same\n"
    "results.csv, results.json, results.md, estimates/ and truth/ as one `rave experiment FILE\n"
    "--out DIR` (timing figures aside), and the cell records, so that the merged folder can be\n"
    "resumed or merged again. The experiment file is read again from where the shards read it.\n"
    "\n"
    "Refused (exit 1, nothing written): a folder without a finished run (shard.toml complete),\n"
    "shards of different experiments or of the same experiment with different inputs (pipeline\n"
    "configs, plugin libraries, sequences, rave build: the experiment's fingerprint), a shard\n"
    "given twice, different N, an experiment file changed since, and missing cells (each named,\n"
    "with its shard).\n";

}  // namespace

int run_experiment_merge(int argc, char** argv) {
  const Args args(argc, argv, 3, {"--out"}, {});
  if (args.help()) {
    std::fputs(kExperimentMergeUsage, stdout);
    return 0;
  }
  if (args.positional().empty()) throw UsageError("expected shard folders: merge DIR... --out DIR");
  std::vector<std::filesystem::path> dirs;
  for (const std::string& dir : args.positional()) dirs.push_back(std::filesystem::absolute(dir));
  const std::filesystem::path out = std::filesystem::absolute(args.require("--out"));

  const std::vector<ex::ShardFolder> shards = ex::read_shards(dirs);
  // The shards read the experiment relative to their working folder; so does the merge, so that
  // every path in the tables is spelled as in a one-process run.
  const ex::ExperimentSource& source = shards.front().manifest.source;
  std::filesystem::current_path(source.working_dir);
  const ex::Experiment experiment = source.load();
  const ex::MergedRun merged = ex::merge_shards(experiment, shards, out);
  ex::write_reports(out, {experiment, merged.cells, merged.sequence_has_truth, merged.wall_seconds,
                          merged.threads});
  ex::Progress(stderr, false, merged.cells.size(), 0).summary(experiment, merged.cells);
  std::fprintf(stderr,
               "rave experiment merge: %zu cells from %zu shards -> %s/results.{csv,json,md}\n",
               merged.cells.size(), shards.size(), out.c_str());
  return 0;
}

}  // namespace rave::cli
