// rave/experiment/shard.hpp - which cells shard i of n runs (rave experiment --shard i/n).
//
// The cells are ordered by their sequence's name, then by their key (cell_key: the pipeline's
// name, and later a seed or a sweep's values), so that the order of the experiment file does not
// matter, and cut into n contiguous runs of near-equal length: shard i (1-based) gets cells
// [floor((i-1) N / n), floor(i N / n)) of that order. Contiguous runs keep the cells of one
// sequence together, so that a shard reads about 1/n of the data rather than all of it. Every
// cell is in exactly one shard; n may exceed the number of cells (some shards are then empty).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "rave/experiment/runner.hpp"
#include "rave/experiment/schema.hpp"

namespace rave::experiment {

struct Shard {
  std::size_t index = 1;  // 1..count
  std::size_t count = 1;

  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
  friend bool operator==(const Shard&, const Shard&) = default;
};

// "i/n" with 1 <= i <= n <= 100000; InputError naming `what` (e.g. "--shard") otherwise.
Shard parse_shard(const std::string& text, const std::string& what);

// The cells of `cells` that `shard` runs, in the order of `cells`.
std::vector<Cell> cells_of_shard(const Experiment& experiment, const std::vector<Cell>& cells,
                                 Shard shard);

}  // namespace rave::experiment
