#include "rave/experiment/fingerprint.hpp"

#include <cstdio>
#include <fstream>

#include "rave/error.hpp"

#ifndef RAVE_VERSION_STRING
#define RAVE_VERSION_STRING "unknown"
#endif

namespace rave::experiment {

Hasher& Hasher::bytes(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    state_ ^= p[i];
    state_ *= 0x100000001b3ull;
  }
  return *this;
}

Hasher& Hasher::text(std::string_view s) {
  integer(s.size());
  return bytes(s.data(), s.size());
}

Hasher& Hasher::number(double value) { return bytes(&value, sizeof value); }

Hasher& Hasher::integer(uint64_t value) { return bytes(&value, sizeof value); }

std::string Hasher::hex() const {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(state_));
  return buffer;
}

std::string file_hash(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot read it to hash its content");
  Hasher h;
  std::vector<char> buffer(1 << 16);
  while (in.read(buffer.data(), static_cast<std::streamsize>(buffer.size())) || in.gcount() > 0) {
    h.bytes(buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  return h.hex();
}

std::string rave_identity() {
  static const std::string identity = [] {
    std::error_code error;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", error);
    return std::string("rave ") + RAVE_VERSION_STRING + " " +
           (error ? std::string("exe-unknown") : file_hash(exe));
  }();
  return identity;
}

namespace {

void hash_selection(Hasher& h, const PluginSelection& selection, rave_plugin_kind kind,
                    const PluginRegistry& registry) {
  h.text(selection.table).text(selection.id);
  for (const PluginOption& o : selection.options) {
    h.text(o.key).integer(o.type).integer(static_cast<uint64_t>(o.int_value));
    h.number(o.double_value).text(o.string_value);
  }
  h.text(file_hash(registry.find(selection.id, kind).library));
}

// Every field of PipelineOptions: a new option must be added here (the config text above
// catches one set in the file meanwhile, not one set by a sweep).
void hash_options(Hasher& h, const PipelineOptions& o) {
  h.integer(static_cast<uint64_t>(o.dimensions)).number(o.max_condition_number).integer(o.seed);
  const GateOptions& g = o.gate;
  h.number(g.min_range).number(g.max_range).number(g.max_azimuth_deg);
  h.number(g.max_elevation_deg).number(g.min_snr);
  const ZeroVelocityOptions& z = o.zero_velocity;
  h.integer(z.enabled).number(z.max_median_doppler).number(z.max_moving_fraction);
  h.number(z.sigma).number(z.max_prior_speed);
  const FilterOptions& f = o.filter;
  h.integer(f.enabled).integer(static_cast<uint64_t>(f.window));
  h.number(f.max_norm_deviation).number(f.max_acceleration);
  const NoiseOptions& n = o.noise;
  h.integer(n.enabled).number(n.sigma_doppler).number(n.sigma_azimuth_deg);
  h.number(n.sigma_elevation_deg).integer(n.estimate).number(n.memory_scans);
  // Hashed only when not the default, so that the fingerprints of configs from before the key stay
  // as they were (a cell finished then is not run again by --resume).
  if (n.min_scale > 0.0) h.number(n.min_scale);
  if (n.level != NoiseLevel::mean) h.integer(static_cast<uint64_t>(n.level));
  const SelectionOptions& m = o.selection;
  h.integer(m.enabled).integer(static_cast<uint64_t>(m.modes)).number(m.min_acceleration);
  h.number(m.max_acceleration).number(m.acceleration_gain);
  h.integer(static_cast<uint64_t>(m.acceleration_window)).number(m.gate_chi2);
  h.integer(static_cast<uint64_t>(m.min_inliers)).integer(static_cast<uint64_t>(m.relock_scans));
  h.number(m.max_gap_s).integer(static_cast<uint64_t>(m.output)).number(m.weak_mode_gate);
  if (m.gate_min_acceleration > 0.0) h.number(m.gate_min_acceleration);
}

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

std::string pipeline_fingerprint(const PipelineSpec& pipeline, const PluginRegistry& registry) {
  Hasher h;
  h.text(pipeline.name).text(read_text(pipeline.config.file));
  hash_options(h, pipeline.config.pipeline);
  hash_selection(h, pipeline.config.pipeline.rejector, RAVE_PLUGIN_KIND_OUTLIER_REJECTOR, registry);
  hash_selection(h, pipeline.config.pipeline.solver, RAVE_PLUGIN_KIND_SOLVER, registry);
  return h.hex();
}

namespace {

void hash_spec(Hasher& h, const SequenceSpec& spec) {
  const io::SourceOptions& o = spec.options;
  h.text(spec.name).text(spec.path.string()).integer(o.skip_bad_rows).text(o.truth.string());
  h.text(o.topic).text(o.fields).text(o.truth_topic);
  for (int k = 0; k < 3; ++k) h.number(o.radar_translation(k));
  for (int k = 0; k < 4; ++k) h.number(o.radar_rotation.coeffs()(k));
}

template <class T>
void hash_values(Hasher& h, const std::vector<T>& values) {
  h.integer(values.size()).bytes(values.data(), values.size() * sizeof(T));
}

}  // namespace

std::string sequence_fingerprint(const SequenceSpec& spec, const LoadedSequence& loaded) {
  Hasher h;
  hash_spec(h, spec);
  h.integer(loaded.scans.size());
  for (const Scan& scan : loaded.scans) {
    h.number(scan.stamp);
    hash_values(h, scan.x);
    hash_values(h, scan.y);
    hash_values(h, scan.z);
    hash_values(h, scan.doppler);
    hash_values(h, scan.snr);
    hash_values(h, scan.label);
  }
  h.integer(loaded.has_truth).integer(loaded.truth.size());
  for (const TruthSample& t : loaded.truth) {
    h.number(t.stamp).number(t.velocity.x()).number(t.velocity.y()).number(t.velocity.z());
  }
  return h.hex();
}

Fingerprints experiment_fingerprints(const Experiment& experiment, const PluginRegistry& registry) {
  Fingerprints prints;
  prints.rave = rave_identity();
  for (const PipelineSpec& p : experiment.pipelines) {
    prints.pipelines.push_back(pipeline_fingerprint(p, registry));
  }
  prints.sequences.resize(experiment.sequences.size());
  return prints;
}

std::string experiment_fingerprint(const Experiment& experiment, const Fingerprints& prints) {
  Hasher h;
  h.text(prints.rave).integer(prints.pipelines.size());
  for (const std::string& p : prints.pipelines) h.text(p);
  h.integer(experiment.sequences.size());
  for (const SequenceSpec& s : experiment.sequences) hash_spec(h, s);
  return h.hex();
}

std::string cell_hash(const Experiment& experiment, const Fingerprints& prints, const Cell& cell) {
  Hasher h;
  h.text(prints.rave).text(cell_key(experiment, cell));
  h.integer(cell.seed.has_value()).integer(cell.seed.value_or(0));
  h.text(prints.pipelines[cell.pipeline]).text(prints.sequences[cell.sequence]);
  return h.hex();
}

}  // namespace rave::experiment
