// A [[sweep]] of the experiment file expanded into pipelines (private to rave_core; the schema
// is rave/experiment/schema.hpp).
//
//   [[sweep]]
//   name = "ransac_ls"  config = "pipelines/ransac_ls.toml"  mode = "grid"   (or "zip")
//   [sweep.values]
//   rejector.inlier_threshold = [0.10, 0.15]
//   rejector.max_iterations = [10, 100]
//
// Each key is TABLE.KEY of the pipeline config (the table one of the config's: pipeline, gate,
// zero_velocity, rejector, solver, filter). "grid" makes every combination, the first key
// varying slowest; "zip" pairs the i-th values of equally long lists. Each combination is the
// config file with those keys set, named "ransac_ls[inlier_threshold=0.1,max_iterations=10]"
// (a key's last part, the whole key where two keys end alike; a key with a single value, the same
// in every combination, is left out of the names).
#pragma once

#include <filesystem>
#include <vector>

#include "rave/config/toml_table.hpp"
#include "rave/experiment/schema.hpp"

namespace rave::experiment {

// `sweep` is the [[sweep]] table; its `values` and `mode` keys are read here (the caller reads
// and finishes the rest). `base` carries the name, label and seeds every combination shares;
// `config_file` is the config, resolved. Every value is read by the config reader, so a bad key
// or value is refused with the experiment file's line and key.
std::vector<PipelineSpec> expand_sweep(TomlTable& sweep, const PipelineSpec& base,
                                       const std::filesystem::path& config_file);

// `message` with "FILE:0:" (a key the sweep added has no line in FILE) read as "FILE:".
std::string without_line_zero(const std::string& message, const std::filesystem::path& file);

}  // namespace rave::experiment
