// rave/plugins/client.hpp - the host's one typed client of the plugin ABI (rave/plugin.h).
//
// Every host-side call into a plugin goes through here: the pipeline, the conformance suite, the
// benchmarks and the test harnesses (PJRT's pjrt_c_api_helpers.h is the model). The client
//  - builds the `rave_config_entry` list of a create call (PluginConfig),
//  - creates an instance and checks that its table is complete for its kind (PluginInstance),
//  - fills the rave_rejector_* / rave_solver_* structs, sets every struct_size, lends host-owned
//    buffers with their capacity (the mask with one guard byte behind it, so that a write past the
//    capacity shows), and turns the status code and last_error into a typed result.
// It does not judge an OK answer: validate_rejector_output / validate_solver_output
// (rave/plugins/validate.hpp) do, with the one strictness the pipeline and the suite share.
//
// Where the ABI grows: a field added in a minor version is added to the request or result types
// here (RejectRequest, RejectResult, SolveRequest, SolveResult), filled or read only when the
// plugin's struct_size covers it; callers keep their code. ABI 1.1 added linear-model rows and
// per-row noise scales to the requests, several hypotheses to RejectResult and capability flags
// to the descriptor: the client refuses to hand a model to a plugin without LINEAR_MODEL, and
// turns a 1.0 rejector's single answer into one hypothesis, so callers see one shape.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rave/config.hpp"
#include "rave/error.hpp"
#include "rave/plugin.h"
#include "rave/scan.hpp"

namespace rave {

class PluginRegistry;

// A plugin library or instance is not acceptable, or a plugin refused to be created; the message
// names the library or plugin and what is wrong.
class PluginError : public InputError {
 public:
  using InputError::InputError;
};

// The typed key/value pairs given to a plugin's create: owns its keys and strings and keeps the
// rave_config_entry list that points into them up to date (copies and moves rebuild it).
class PluginConfig {
 public:
  PluginConfig() = default;
  PluginConfig(const PluginConfig& other) : options_(other.options_) { rebuild(); }
  PluginConfig(PluginConfig&& other) noexcept : options_(std::move(other.options_)) { rebuild(); }
  PluginConfig& operator=(const PluginConfig& other);
  PluginConfig& operator=(PluginConfig&& other) noexcept;

  // The host config's options as load_config() read them (their lines stay for messages).
  static PluginConfig from_options(const std::vector<PluginOption>& options);

  PluginConfig& set(const std::string& key, bool value);
  PluginConfig& set(const std::string& key, int value) { return set(key, int64_t{value}); }
  PluginConfig& set(const std::string& key, int64_t value);
  PluginConfig& set(const std::string& key, double value);
  PluginConfig& set(const std::string& key, const std::string& value);
  PluginConfig& set(const std::string& key, const char* value) {
    return set(key, std::string(value));
  }
  PluginConfig& add(const PluginOption& option);

  // The config to pass to create, valid while this object lives and is not changed.
  const rave_config& view() const { return config_; }
  std::size_t size() const { return options_.size(); }
  const std::vector<PluginOption>& options() const { return options_; }

 private:
  void rebuild();
  std::vector<PluginOption> options_;
  std::vector<rave_config_entry> entries_;
  rave_config config_{sizeof(rave_config), 0, nullptr};
};

struct CreateResult;

// A borrowed array: pointer and length, for one call. Not std::span because rave_ros_node
// includes this header from C++17 (the ROS 1 message headers do not compile as C++20).
template <class T>
class BorrowedArray {
 public:
  BorrowedArray() = default;
  BorrowedArray(const std::vector<T>& values) : data_(values.data()), size_(values.size()) {}
  BorrowedArray(const T* data, std::size_t size) : data_(data), size_(size) {}
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  const T* data_ = nullptr;
  std::size_t size_ = 0;
};

// The unknowns of a problem: the velocity (3 values, vz = 0 in 2-D) or a linear model's n
// values, and their covariance. Fixed capacity (RAVE_MAX_UNKNOWNS): never allocates.
using Solution = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, RAVE_MAX_UNKNOWNS, 1>;
using SolutionCovariance =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, RAVE_MAX_UNKNOWNS, RAVE_MAX_UNKNOWNS>;

// A linear measurement model (ABI 1.1): n unknowns, one row a_i and one measurement b_i per
// detection of the scan it is passed with, residual r_i = b_i + a_i . x. Borrowed for one call.
struct LinearModelView {
  int unknowns = 0;                    // n, 1..RAVE_MAX_UNKNOWNS
  BorrowedArray<double> rows;          // count x n, row-major
  BorrowedArray<double> measurements;  // count values
};

// The capabilities a descriptor announces (0 for a 1.0 descriptor, whose struct_size does not
// cover the field).
rave_capabilities descriptor_capabilities(const rave_plugin_descriptor& descriptor);

// The inputs of one reject call. The scan is borrowed for the call.
struct RejectRequest {
  const Scan* scan = nullptr;            // required
  int dimensions = 3;                    // 2 or 3, passed on as is (a plugin refuses anything else)
  std::optional<Eigen::Vector3d> prior;  // the last accepted estimate (vz = 0 in 2-D)
  uint64_t seed = 0;                     // the call's only source of randomness
  // The capacity announced for the mask; default the detection count. Smaller only to test that
  // a plugin refuses it (the conformance suite).
  std::optional<uint32_t> mask_capacity;
  // ABI 1.1. A model goes only to a plugin with RAVE_CAPABILITY_LINEAR_MODEL (else PluginError);
  // with a model, the prior is `prior_solution` (n values) and `prior` is not used.
  const LinearModelView* model = nullptr;
  std::optional<Solution> prior_solution;
  BorrowedArray<double> row_scale;  // one s_i > 0 per detection, or empty
  // Up to this many modes are asked for (0: none, only the 1.0 fields); with `hypothesis_masks`
  // each mode's inlier mask too. A plugin without RAVE_CAPABILITY_HYPOTHESES gives one.
  uint32_t max_hypotheses = 0;
  bool hypothesis_masks = false;
};

// One mode of a rejector's consensus, best first in RejectResult::hypotheses.
struct Hypothesis {
  uint32_t inliers = 0;
  Solution solution;              // 3 values (the velocity) without a model, else n
  SolutionCovariance covariance;  // as solution; all NaN when the plugin gave none
  double score = NAN;             // the plugin's units (as rave_rejector_stats.score)
  double log_likelihood = NAN;    // comparable between the modes of one call; NaN: unknown
  BorrowedArray<uint8_t> mask;    // into RejectResult's buffers; empty when not asked for
};

// What one reject call gave. Reused across calls, its buffers keep their capacity.
struct RejectResult {
  rave_status status = RAVE_STATUS_INTERNAL_ERROR;
  std::string error;  // last_error when status is not OK
  Eigen::Vector3d velocity = Eigen::Vector3d::Constant(NAN);
  // One flag per detection; the client fills it with kUnwrittenFlag first, so a flag the plugin
  // did not write shows.
  std::vector<uint8_t> mask;
  bool wrote_past_mask = false;  // the plugin wrote behind mask_capacity (into the guard byte)
  rave_rejector_stats stats{};
  // ABI 1.1. With a model: the best mode's n values (else empty).
  Solution solution;
  // When the request asked for hypotheses (max_hypotheses > 0): at least one when ok(), the
  // first being the fields above (for a 1.0 plugin, or one that wrote none, it is made from
  // them: covariance and log-likelihood NaN).
  std::vector<Hypothesis> hypotheses;
  bool wrote_too_many_hypotheses = false;          // hypothesis_count > the capacity given
  std::vector<rave_hypothesis> hypothesis_buffer;  // what the plugin wrote (capacity entries)
  std::vector<uint8_t> hypothesis_mask_buffer;     // capacity x count flags (+ a guard byte)
  bool ok() const { return status == RAVE_STATUS_OK; }
};

// The inputs of one solve call, borrowed for the call.
struct SolveRequest {
  const Scan* scan = nullptr;          // required
  int dimensions = 3;                  // 2 or 3, passed on as is
  BorrowedArray<uint8_t> inlier_mask;  // one flag per detection, or empty: every detection
  BorrowedArray<double> weights;       // one weight per detection, or empty: the solver's own
  Eigen::Vector3d initial_velocity = Eigen::Vector3d::Zero();
  // ABI 1.1, as in RejectRequest: a model only for LINEAR_MODEL plugins; then the start is
  // `initial_solution` (n values; zero when empty).
  const LinearModelView* model = nullptr;
  Solution initial_solution;
  BorrowedArray<double> row_scale;  // one s_i > 0 per detection, or empty
};

struct SolveResult {
  rave_status status = RAVE_STATUS_INTERNAL_ERROR;
  std::string error;  // last_error when status is not OK
  Eigen::Vector3d velocity = Eigen::Vector3d::Constant(NAN);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Constant(NAN);  // as the plugin wrote it
  rave_solver_stats stats{};
  // ABI 1.1, with a model only (else empty): the n values and their n x n covariance.
  Solution solution;
  SolutionCovariance solution_covariance;
  bool ok() const { return status == RAVE_STATUS_OK; }
};

// The value a mask flag has before the plugin writes it: neither 0 nor 1.
inline constexpr uint8_t kUnwrittenFlag = 0xAB;

// One owned plugin instance (destroyed with the plugin's own destroy) and the typed calls on it.
// Not thread-safe, like the instance it wraps: one PluginInstance per thread.
class PluginInstance {
 public:
  // Creates `descriptor`'s plugin with `config`; throws PluginError naming the plugin, the
  // status and the plugin's message.
  explicit PluginInstance(const rave_plugin_descriptor& descriptor,
                          const PluginConfig& config = {});
  // Creates the plugin a config's [rejector] or [solver] table selects. Messages name
  // `config_file` and the line of the offending key. Throws InputError / PluginError.
  PluginInstance(const PluginRegistry& registry, const PluginSelection& selection,
                 rave_plugin_kind kind, const std::filesystem::path& config_file);
  ~PluginInstance();
  PluginInstance(PluginInstance&& other) noexcept;
  PluginInstance& operator=(PluginInstance&& other) noexcept;
  PluginInstance(const PluginInstance&) = delete;
  PluginInstance& operator=(const PluginInstance&) = delete;

  const rave_plugin_descriptor& descriptor() const { return *descriptor_; }
  std::string id() const { return descriptor_->id; }
  rave_plugin_kind kind() const { return descriptor_->kind; }
  rave_capabilities capabilities() const { return descriptor_capabilities(*descriptor_); }
  bool has_capability(rave_capabilities bits) const { return (capabilities() & bits) == bits; }
  // The instance's message for its last failed call ("" when none).
  std::string last_error() const;

  // One reject call (a rejector instance only). `result` keeps its buffers across calls, so the
  // pipeline's steady state allocates nothing. Throws std::invalid_argument for a host bug (no
  // scan, not a rejector, a model or row scales of the wrong length) and PluginError for a
  // model given to a plugin without RAVE_CAPABILITY_LINEAR_MODEL.
  void reject(const RejectRequest& request, RejectResult& result);
  RejectResult reject(const RejectRequest& request);
  // One solve call (a solver instance only); throws std::invalid_argument for a host bug (no
  // scan, not a solver, a mask, weights, model or row scales of the wrong length) and
  // PluginError for a model given to a plugin without RAVE_CAPABILITY_LINEAR_MODEL.
  void solve(const SolveRequest& request, SolveResult& result);
  SolveResult solve(const SolveRequest& request);

 private:
  friend CreateResult try_create(const rave_plugin_descriptor&, const rave_config*);
  PluginInstance(const rave_plugin_descriptor& descriptor, rave_plugin_instance* adopted) noexcept
      : descriptor_(&descriptor), instance_(adopted) {}
  // The checks and the refusal shared by reject and solve for the 1.1 inputs.
  void check_model_inputs(const LinearModelView* model, const BorrowedArray<double>& row_scale,
                          std::size_t count, const char* call) const;

  const rave_plugin_descriptor* descriptor_ = nullptr;
  rave_plugin_instance* instance_ = nullptr;
};

// One call of a descriptor's create, never throwing for the plugin's refusal.
struct CreateResult {
  std::optional<PluginInstance> instance;  // set when created and the instance table is complete
  rave_status status = RAVE_STATUS_INTERNAL_ERROR;  // what create returned
  std::string message;       // create's message on a refusal, or what the instance table lacks
  int32_t entry_index = -1;  // the config entry create blamed, -1 when none
  bool refused_but_set_out = false;  // refused and still wrote *out (destroyed by the client)
  bool ok() const { return instance.has_value(); }
};

// Makes an instance of `descriptor` with `config` (nullptr: create(NULL, ...), all defaults).
CreateResult try_create(const rave_plugin_descriptor& descriptor, const rave_config* config);

// What the instance table lacks for a plugin of `kind`, or "" when it is complete: struct_size,
// destroy, last_error (which must not return NULL), and reject or solve as the kind requires
// (and the other NULL).
std::string instance_table_problem(const rave_plugin_instance& instance, rave_plugin_kind kind);

}  // namespace rave
