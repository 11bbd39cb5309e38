#include "rave/plugins/client.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "rave/loader.hpp"
#include "rave/plugins/abi_text.hpp"

namespace rave {

// ---------------------------------------------------------------------------------------------
// PluginConfig
// ---------------------------------------------------------------------------------------------

PluginConfig& PluginConfig::operator=(const PluginConfig& other) {
  if (this != &other) {
    options_ = other.options_;
    rebuild();
  }
  return *this;
}

PluginConfig& PluginConfig::operator=(PluginConfig&& other) noexcept {
  options_ = std::move(other.options_);
  rebuild();
  return *this;
}

PluginConfig PluginConfig::from_options(const std::vector<PluginOption>& options) {
  PluginConfig config;
  config.options_ = options;
  config.rebuild();
  return config;
}

PluginConfig& PluginConfig::set(const std::string& key, bool value) {
  PluginOption o;
  o.key = key;
  o.type = RAVE_VALUE_BOOL;
  o.int_value = value ? 1 : 0;
  return add(o);
}

PluginConfig& PluginConfig::set(const std::string& key, int64_t value) {
  PluginOption o;
  o.key = key;
  o.type = RAVE_VALUE_INT;
  o.int_value = value;
  return add(o);
}

PluginConfig& PluginConfig::set(const std::string& key, double value) {
  PluginOption o;
  o.key = key;
  o.type = RAVE_VALUE_DOUBLE;
  o.double_value = value;
  return add(o);
}

PluginConfig& PluginConfig::set(const std::string& key, const std::string& value) {
  PluginOption o;
  o.key = key;
  o.type = RAVE_VALUE_STRING;
  o.string_value = value;
  return add(o);
}

PluginConfig& PluginConfig::add(const PluginOption& option) {
  options_.push_back(option);
  rebuild();
  return *this;
}

// The entries point into options_, whose strings move when the vector grows or is copied: every
// change rebuilds the whole list (a config has a handful of entries).
void PluginConfig::rebuild() {
  entries_.clear();
  for (const PluginOption& o : options_) {
    rave_config_entry e{};
    e.struct_size = sizeof(rave_config_entry);
    e.type = o.type;
    e.key = o.key.c_str();
    e.int_value = o.int_value;
    e.double_value = o.double_value;
    e.string_value = o.type == RAVE_VALUE_STRING ? o.string_value.c_str() : nullptr;
    entries_.push_back(e);
  }
  config_ = {sizeof(rave_config), static_cast<uint32_t>(entries_.size()),
             entries_.empty() ? nullptr : entries_.data()};
}

// ---------------------------------------------------------------------------------------------
// Creating an instance
// ---------------------------------------------------------------------------------------------

std::string instance_table_problem(const rave_plugin_instance& instance, rave_plugin_kind kind) {
  if (instance.struct_size < sizeof(rave_plugin_instance)) return "instance struct_size too small";
  if (instance.destroy == nullptr) return "no destroy";
  if (instance.last_error == nullptr) return "no last_error";
  if (kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR &&
      (instance.reject == nullptr || instance.solve != nullptr)) {
    return "a rejector must set reject and leave solve NULL";
  }
  if (kind == RAVE_PLUGIN_KIND_SOLVER &&
      (instance.solve == nullptr || instance.reject != nullptr)) {
    return "a solver must set solve and leave reject NULL";
  }
  if (instance.last_error(&instance) == nullptr)
    return "last_error() returned NULL (expected \"\")";
  return {};
}

CreateResult try_create(const rave_plugin_descriptor& descriptor, const rave_config* config) {
  CreateResult result;
  char message[1024] = {0};
  rave_create_error error{sizeof(rave_create_error), sizeof message, message, -1};
  rave_plugin_instance* raw = nullptr;
  result.status = descriptor.create(config, &raw, &error);
  message[sizeof message - 1] = '\0';  // a plugin that ignored the capacity is cut here
  result.message = message;
  result.entry_index = error.entry_index;
  if (result.status != RAVE_STATUS_OK || raw == nullptr) {
    if (raw != nullptr) {
      result.refused_but_set_out = true;
      if (raw->struct_size >= sizeof(rave_plugin_instance) && raw->destroy != nullptr) {
        raw->destroy(raw);
      }
    }
    if (result.status == RAVE_STATUS_OK) result.message = "create returned ok but no instance";
    return result;
  }
  const std::string problem = instance_table_problem(*raw, descriptor.kind);
  if (!problem.empty()) {
    if (raw->struct_size >= sizeof(rave_plugin_instance) && raw->destroy != nullptr) {
      raw->destroy(raw);
    }
    result.message = "malformed instance: " + problem;
    return result;
  }
  result.instance.emplace(PluginInstance(descriptor, raw));
  return result;
}

PluginInstance::PluginInstance(const rave_plugin_descriptor& descriptor, const PluginConfig& config)
    : descriptor_(&descriptor) {
  CreateResult created = try_create(descriptor, &config.view());
  if (!created.ok()) {
    throw PluginError("plugin '" + std::string(descriptor.id) + "' could not be created (" +
                      plugin_status_name(created.status) +
                      "): " + (created.message.empty() ? "no reason given" : created.message));
  }
  std::swap(instance_, created.instance->instance_);
}

namespace {

// "file:line" of the option create blamed, else of the `plugin` key.
std::string blamed_location(const PluginSelection& selection, const std::filesystem::path& file,
                            int32_t entry_index) {
  std::string at = file.string();
  if (entry_index >= 0 && static_cast<std::size_t>(entry_index) < selection.options.size()) {
    at += ":" + std::to_string(selection.options[static_cast<std::size_t>(entry_index)].line);
  } else if (selection.line > 0) {
    at += ":" + std::to_string(selection.line);
  }
  return at;
}

}  // namespace

PluginInstance::PluginInstance(const PluginRegistry& registry, const PluginSelection& selection,
                               rave_plugin_kind kind, const std::filesystem::path& config_file) {
  const std::string where =
      config_file.string() + (selection.line > 0 ? ":" + std::to_string(selection.line) : "");
  const PluginInfo* info = nullptr;
  try {
    info = &registry.find(selection.id, kind);
  } catch (const PluginError& e) {
    throw PluginError(where + ": key '" + selection.table + ".plugin': " + e.what());
  }
  descriptor_ = info->descriptor;
  const PluginConfig config = PluginConfig::from_options(selection.options);
  CreateResult created = try_create(*descriptor_, &config.view());
  if (created.ok()) {
    std::swap(instance_, created.instance->instance_);
    return;
  }
  if (created.status == RAVE_STATUS_OK) {  // created, but the instance table is incomplete
    throw PluginError(info->library.string() + ": plugin '" + selection.id + "' made a " +
                      created.message);
  }
  throw InputError(blamed_location(selection, config_file, created.entry_index) + ": [" +
                   selection.table + "] plugin '" + selection.id + "' (" + info->library.string() +
                   ") refused its configuration: " +
                   (created.message.empty() ? "no reason given" : created.message) + " (status " +
                   std::to_string(created.status) + ")");
}

PluginInstance::~PluginInstance() {
  if (instance_ != nullptr) instance_->destroy(instance_);
}

PluginInstance::PluginInstance(PluginInstance&& other) noexcept
    : descriptor_(other.descriptor_), instance_(other.instance_) {
  other.instance_ = nullptr;
}

PluginInstance& PluginInstance::operator=(PluginInstance&& other) noexcept {
  if (this != &other) {
    if (instance_ != nullptr) instance_->destroy(instance_);
    descriptor_ = other.descriptor_;
    instance_ = other.instance_;
    other.instance_ = nullptr;
  }
  return *this;
}

std::string PluginInstance::last_error() const {
  const char* message = instance_->last_error(instance_);
  return message != nullptr ? message : "";
}

// ---------------------------------------------------------------------------------------------
// The calls
// ---------------------------------------------------------------------------------------------

rave_capabilities descriptor_capabilities(const rave_plugin_descriptor& descriptor) {
  return RAVE_STRUCT_HAS_FIELD(&descriptor, rave_plugin_descriptor, capabilities)
             ? descriptor.capabilities
             : 0u;
}

void PluginInstance::check_model_inputs(const LinearModelView* model,
                                        const BorrowedArray<double>& row_scale, std::size_t count,
                                        const char* call) const {
  if (!row_scale.empty() && row_scale.size() != count) {
    throw std::invalid_argument(std::string(call) + ": " + std::to_string(row_scale.size()) +
                                " row scales for " + std::to_string(count) + " detections");
  }
  if (model == nullptr) return;
  const auto n = static_cast<std::size_t>(model->unknowns);
  if (model->unknowns < 1 || model->unknowns > RAVE_MAX_UNKNOWNS ||
      model->rows.size() != count * n || model->measurements.size() != count) {
    throw std::invalid_argument(std::string(call) + ": a linear model of " +
                                std::to_string(model->unknowns) + " unknowns with " +
                                std::to_string(model->rows.size()) + " row values and " +
                                std::to_string(model->measurements.size()) + " measurements for " +
                                std::to_string(count) + " detections");
  }
  if (!has_capability(RAVE_CAPABILITY_LINEAR_MODEL)) {
    throw PluginError("plugin '" + id() + "' cannot solve a linear model of " + std::to_string(n) +
                      " unknowns: it does not announce RAVE_CAPABILITY_LINEAR_MODEL (ABI 1.1; "
                      "a plugin built for ABI 1.0 serves the single-radar Doppler model only)");
  }
}

namespace {

rave_linear_model abi_model(const LinearModelView& model, std::size_t count) {
  rave_linear_model m{};
  m.struct_size = sizeof m;
  m.unknowns = static_cast<uint32_t>(model.unknowns);
  m.count = static_cast<uint32_t>(count);
  m.rows = model.rows.data();
  m.measurements = model.measurements.data();
  return m;
}

Solution solution_from(const double* values, int n) {
  Solution x(n);
  for (int k = 0; k < n; ++k) x(k) = values[k];
  return x;
}

SolutionCovariance covariance_from(const double* values, int n) {
  SolutionCovariance c(n, n);
  for (int r = 0; r < n; ++r) {
    for (int k = 0; k < n; ++k) c(r, k) = values[n * r + k];
  }
  return c;
}

// The hypotheses a reject call wrote, or the one its 1.0 fields describe.
void read_hypotheses(const rave_rejector_output& output, std::size_t count, int n,
                     RejectResult& result) {
  const std::vector<rave_hypothesis>& written = result.hypothesis_buffer;
  result.hypotheses.clear();
  result.wrote_too_many_hypotheses = output.hypothesis_count > output.hypothesis_capacity;
  const uint32_t modes = std::min(output.hypothesis_count, output.hypothesis_capacity);
  const bool masks = output.hypothesis_masks != nullptr;
  if (modes == 0) {
    Hypothesis only;
    only.inliers = result.stats.inliers;
    only.solution =
        result.solution.size() > 0 ? result.solution : Solution(Eigen::Vector3d(result.velocity));
    only.covariance = SolutionCovariance::Constant(n, n, NAN);
    only.score = result.stats.score;
    only.mask = BorrowedArray<uint8_t>(result.mask.data(), masks ? count : 0);
    result.hypotheses.push_back(only);
    return;
  }
  for (uint32_t k = 0; k < modes; ++k) {
    const rave_hypothesis& h = written[k];
    Hypothesis mode;
    mode.inliers = h.inliers;
    mode.solution = solution_from(h.solution, n);
    mode.covariance = covariance_from(h.covariance, n);
    mode.score = h.score;
    mode.log_likelihood = h.log_likelihood;
    if (masks) {
      mode.mask = BorrowedArray<uint8_t>(result.hypothesis_mask_buffer.data() + k * count, count);
    }
    result.hypotheses.push_back(mode);
  }
}

}  // namespace

void PluginInstance::reject(const RejectRequest& request, RejectResult& result) {
  if (request.scan == nullptr) throw std::invalid_argument("reject: no scan");
  if (kind() != RAVE_PLUGIN_KIND_OUTLIER_REJECTOR) {
    throw std::invalid_argument("reject called on the solver '" + id() + "'");
  }
  const auto count = static_cast<uint32_t>(request.scan->size());
  check_model_inputs(request.model, request.row_scale, count, "reject");
  rave_rejector_input input{};
  input.struct_size = sizeof input;
  input.dimensions = static_cast<uint32_t>(request.dimensions);
  input.detections = request.scan->view();
  if (request.prior) {
    input.has_prior = 1;
    for (int k = 0; k < 3; ++k) input.prior_velocity[k] = (*request.prior)(k);
  }
  input.seed = request.seed;
  rave_linear_model model{};
  const int n = request.model != nullptr ? request.model->unknowns : 3;
  if (request.model != nullptr) {
    model = abi_model(*request.model, count);
    input.model = &model;
    input.has_prior = request.prior_solution ? 1 : 0;
    if (request.prior_solution) {
      for (int k = 0; k < n; ++k) input.prior_solution[k] = (*request.prior_solution)(k);
    }
  }
  input.row_scale = request.row_scale.empty() ? nullptr : request.row_scale.data();
  // One guard byte behind the announced capacity: a plugin that writes past it changes the
  // guard (inside our buffer, so no memory is damaged) and the validator says so.
  result.mask.assign(count + 1, kUnwrittenFlag);
  rave_rejector_output output{};
  output.struct_size = sizeof output;
  output.mask_capacity = request.mask_capacity.value_or(count);
  output.inlier_mask = result.mask.data();
  std::fill(std::begin(output.solution), std::end(output.solution), NAN);
  // The host-owned hypothesis arrays, only when asked for (1.0 callers pay nothing).
  if (request.max_hypotheses > 0) {
    result.hypothesis_buffer.assign(request.max_hypotheses, rave_hypothesis{});
    output.hypothesis_capacity = request.max_hypotheses;
    output.hypotheses = result.hypothesis_buffer.data();
    if (request.hypothesis_masks) {
      result.hypothesis_mask_buffer.assign(std::size_t{request.max_hypotheses} * count + 1,
                                           kUnwrittenFlag);
      output.hypothesis_masks = result.hypothesis_mask_buffer.data();
    }
  }
  result.stats = {};
  result.stats.struct_size = sizeof result.stats;
  result.status = instance_->reject(instance_, &input, &output, &result.stats);
  result.wrote_past_mask = result.mask[count] != kUnwrittenFlag ||
                           (output.hypothesis_masks != nullptr &&
                            result.hypothesis_mask_buffer.back() != kUnwrittenFlag);
  result.mask.resize(count);  // keeps the capacity: the next call allocates nothing
  result.velocity = Eigen::Vector3d(output.velocity[0], output.velocity[1], output.velocity[2]);
  result.solution = request.model != nullptr ? solution_from(output.solution, n) : Solution();
  result.hypotheses.clear();
  if (result.ok()) {
    result.error.clear();
    if (request.max_hypotheses > 0) read_hypotheses(output, count, n, result);
  } else {
    result.error = last_error();
  }
}

RejectResult PluginInstance::reject(const RejectRequest& request) {
  RejectResult result;
  reject(request, result);
  return result;
}

void PluginInstance::solve(const SolveRequest& request, SolveResult& result) {
  if (request.scan == nullptr) throw std::invalid_argument("solve: no scan");
  if (kind() != RAVE_PLUGIN_KIND_SOLVER) {
    throw std::invalid_argument("solve called on the rejector '" + id() + "'");
  }
  const std::size_t count = request.scan->size();
  if (!request.inlier_mask.empty() && request.inlier_mask.size() != count) {
    throw std::invalid_argument("solve: the inlier mask has " +
                                std::to_string(request.inlier_mask.size()) + " flags for " +
                                std::to_string(count) + " detections");
  }
  if (!request.weights.empty() && request.weights.size() != count) {
    throw std::invalid_argument("solve: " + std::to_string(request.weights.size()) +
                                " weights for " + std::to_string(count) + " detections");
  }
  check_model_inputs(request.model, request.row_scale, count, "solve");
  rave_solver_input input{};
  input.struct_size = sizeof input;
  input.dimensions = static_cast<uint32_t>(request.dimensions);
  input.detections = request.scan->view();
  input.inlier_mask = request.inlier_mask.empty() ? nullptr : request.inlier_mask.data();
  input.weights = request.weights.empty() ? nullptr : request.weights.data();
  for (int k = 0; k < 3; ++k) input.initial_velocity[k] = request.initial_velocity(k);
  rave_linear_model model{};
  const int n = request.model != nullptr ? request.model->unknowns : 0;
  if (request.model != nullptr) {
    model = abi_model(*request.model, count);
    input.model = &model;
    for (int k = 0; k < n && k < request.initial_solution.size(); ++k) {
      input.initial_solution[k] = request.initial_solution(k);
    }
  }
  input.row_scale = request.row_scale.empty() ? nullptr : request.row_scale.data();
  rave_solver_output output{};
  output.struct_size = sizeof output;
  std::fill(std::begin(output.solution), std::end(output.solution), NAN);
  std::fill(std::begin(output.solution_covariance), std::end(output.solution_covariance), NAN);
  result.stats = {};
  result.stats.struct_size = sizeof result.stats;
  result.status = instance_->solve(instance_, &input, &output, &result.stats);
  for (int r = 0; r < 3; ++r) {
    result.velocity(r) = output.velocity[r];
    for (int c = 0; c < 3; ++c) result.covariance(r, c) = output.covariance[3 * r + c];
  }
  result.solution = n > 0 ? solution_from(output.solution, n) : Solution();
  result.solution_covariance =
      n > 0 ? covariance_from(output.solution_covariance, n) : SolutionCovariance();
  if (result.ok()) {
    result.error.clear();
  } else {
    result.error = last_error();
  }
}

SolveResult PluginInstance::solve(const SolveRequest& request) {
  SolveResult result;
  solve(request, result);
  return result;
}

}  // namespace rave
