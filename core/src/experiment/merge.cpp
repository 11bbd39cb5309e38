#include "rave/experiment/merge.hpp"

#include <algorithm>
#include <map>

#include "rave/error.hpp"
#include "rave/experiment/fingerprint.hpp"
#include "rave/experiment/progress.hpp"
#include "rave/experiment/shard.hpp"

namespace rave::experiment {

namespace {

bool same_source(const ExperimentSource& a, const ExperimentSource& b) {
  const auto scans = [](const ExperimentSource& s) {
    if (!s.one_sequence) return std::string();
    const SequenceSpec& q = *s.one_sequence;
    return q.path.string() + "\n" + q.name + "\n" + q.options.topic + "\n" + q.options.fields +
           "\n" + q.options.truth.string() + "\n" + q.options.truth_topic;
  };
  return a.file == b.file && a.working_dir == b.working_dir && a.data_root == b.data_root &&
         a.one_sequence.has_value() == b.one_sequence.has_value() && scans(a) == scans(b);
}

std::string where(const ShardFolder& s) {
  return s.dir.string() + " (shard " + s.manifest.shard.text() + ")";
}

void check_same_run(const ShardFolder& first, const ShardFolder& other) {
  const ShardManifest& a = first.manifest;
  const ShardManifest& b = other.manifest;
  const std::string both = where(first) + " and " + where(other);
  if (!same_source(a.source, b.source)) {
    throw InputError("rave experiment merge: " + both + " are shards of different experiments: " +
                     (a.source.working_dir / a.source.file).string() + " and " +
                     (b.source.working_dir / b.source.file).string() +
                     " (or another --data-root / --scans)");
  }
  if (a.fingerprint != b.fingerprint) {
    throw InputError("rave experiment merge: " + both +
                     " ran different inputs: experiment "
                     "fingerprints " +
                     a.fingerprint + " and " + b.fingerprint +
                     " (a pipeline config, plugin library, sequence or the rave build changed "
                     "between them); rerun the older shards");
  }
  if (a.shard.count != b.shard.count) {
    throw InputError("rave experiment merge: " + both +
                     " cut the experiment into different "
                     "numbers of shards");
  }
  if (a.shard.index == b.shard.index) {
    throw InputError("rave experiment merge: " + both + " are the same shard, given twice");
  }
}

void copy_atomically(const std::filesystem::path& from, const std::filesystem::path& to) {
  std::filesystem::path temporary = to;
  temporary += ".tmp.merge";
  std::error_code error;
  std::filesystem::copy_file(from, temporary, std::filesystem::copy_options::overwrite_existing,
                             error);
  if (!error) std::filesystem::rename(temporary, to, error);
  if (error) {
    std::filesystem::remove(temporary);
    throw InputError(to.string() + ": cannot copy " + from.string() + " there: " + error.message());
  }
}

struct Owner {
  Shard shard;
  const ShardFolder* folder = nullptr;  // nullptr: that shard was not given
};

// For each cell, its shard and that shard's folder.
std::vector<Owner> owners(const Experiment& experiment, const std::vector<Cell>& cells,
                          const std::vector<ShardFolder>& shards) {
  std::map<Cell, Owner> owner;
  const std::size_t n = shards.front().manifest.shard.count;
  for (std::size_t i = 1; i <= n; ++i) {
    const auto given = std::find_if(shards.begin(), shards.end(), [&](const ShardFolder& s) {
      return s.manifest.shard.index == i;
    });
    for (const Cell& c : cells_of_shard(experiment, cells, {i, n})) {
      owner[c] = {{i, n}, given == shards.end() ? nullptr : &*given};
    }
  }
  std::vector<Owner> out;
  for (const Cell& c : cells) out.push_back(owner.at(c));
  return out;
}

// Every cell's record from its shard; InputError naming every missing one.
std::vector<StoredCell> collect_records(const Experiment& experiment,
                                        const std::vector<Cell>& cells,
                                        const std::vector<Owner>& owner) {
  std::vector<StoredCell> records(cells.size());
  std::string missing;
  std::size_t count = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    std::optional<StoredCell> stored;
    if (owner[i].folder != nullptr)
      stored = CellStore(owner[i].folder->dir).load(experiment, cells[i]);
    if (stored) {
      records[i] = std::move(*stored);
      continue;
    }
    ++count;
    missing +=
        "\n  " + cell_title(experiment, cells[i]) + ": " +
        (owner[i].folder != nullptr ? "no record in " + where(*owner[i].folder)
                                    : "its shard " + owner[i].shard.text() + " was not given");
  }
  if (count > 0) {
    throw InputError("rave experiment merge: " + std::to_string(count) + " of " +
                     std::to_string(cells.size()) + " cells are missing:" + missing);
  }
  return records;
}

// The estimates, records and truth files of the shards, into one folder.
void copy_outputs(const Experiment& experiment, const std::vector<Cell>& cells,
                  const std::vector<Owner>& owner, const std::vector<StoredCell>& records,
                  const CellStore& out) {
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const CellStore from(owner[i].folder->dir);
    const CellResult& r = records[i].result;
    if (r.outcome == CellOutcome::ok) {
      copy_atomically(from.dir() / r.estimates_file, out.dir() / r.estimates_file);
    }
    copy_atomically(from.record_file(experiment, cells[i]), out.record_file(experiment, cells[i]));
  }
}

}  // namespace

std::vector<ShardFolder> read_shards(const std::vector<std::filesystem::path>& dirs) {
  std::vector<ShardFolder> shards;
  for (const auto& dir : dirs) {
    shards.push_back({dir, CellStore(dir).load_manifest()});
    if (!shards.back().manifest.complete) {
      throw InputError("rave experiment merge: " + where(shards.back()) +
                       " did not finish (killed or failed?): run it again with --resume");
    }
    for (std::size_t i = 0; i + 1 < shards.size(); ++i) check_same_run(shards[i], shards.back());
  }
  if (shards.empty()) throw InputError("rave experiment merge: expected shard folders, found none");
  return shards;
}

MergedRun merge_shards(const Experiment& experiment, const std::vector<ShardFolder>& shards,
                       const std::filesystem::path& out_dir) {
  PluginRegistry registry;
  load_plugins(experiment, registry);
  const Fingerprints prints = experiment_fingerprints(experiment, registry);
  const ShardManifest& first = shards.front().manifest;
  if (experiment_fingerprint(experiment, prints) != first.fingerprint) {
    throw InputError("rave experiment merge: " + first.source.file.string() +
                     " is no longer the experiment the shards ran: a pipeline config, plugin "
                     "library, sequence or the rave build changed since (fingerprint " +
                     experiment_fingerprint(experiment, prints) + ", the shards' " +
                     first.fingerprint + ")");
  }
  const std::vector<Cell> cells = cells_of(experiment);
  const std::vector<Owner> owner = owners(experiment, cells, shards);
  std::vector<StoredCell> records = collect_records(experiment, cells, owner);

  const CellStore out(out_dir);
  out.create_folders();
  copy_outputs(experiment, cells, owner, records, out);
  MergedRun merged;
  merged.sequence_has_truth.assign(experiment.sequences.size(), false);
  ShardManifest manifest = first;
  manifest.shard = {1, 1};
  manifest.sequences.clear();
  for (const ShardFolder& shard : shards) {
    merged.threads = std::max(merged.threads, shard.manifest.threads);
    merged.wall_seconds = std::max(merged.wall_seconds, shard.manifest.wall_seconds);
    for (const LoadedSequenceInfo& s : shard.manifest.sequences) {
      if (s.index >= experiment.sequences.size() || !s.has_truth ||
          merged.sequence_has_truth[s.index]) {
        continue;
      }
      merged.sequence_has_truth[s.index] = true;
      const std::string truth = "truth/" + file_name(experiment.sequences[s.index].name) + ".csv";
      copy_atomically(shard.dir / truth, out.dir() / truth);
    }
  }
  for (std::size_t s = 0; s < experiment.sequences.size(); ++s) {
    manifest.sequences.push_back({s, merged.sequence_has_truth[s]});
  }
  for (StoredCell& r : records) merged.cells.push_back(std::move(r.result));
  manifest.threads = merged.threads;
  manifest.wall_seconds = merged.wall_seconds;
  out.save_manifest(manifest);
  return merged;
}

}  // namespace rave::experiment
