// rave/sdk/plugin.hpp - write a rave plugin as a small C++ class.
//
// The SDK implements the C ABI of rave/plugin.h so that a plugin author writes only the
// estimator:
//
//   struct MyOptions {
//     double inlier_threshold = 0.15;  // the one place the default is written
//   };
//   inline const rave::sdk::OptionTable<MyOptions> kMyOptions{{rave::sdk::option(
//       "inlier_threshold", &MyOptions::inlier_threshold, rave::sdk::Range::greater_than(0),
//       "Inlier bound [m/s], > 0.")}};
//
//   class MyRejector final : public rave::sdk::OutlierRejector {
//    public:
//     explicit MyRejector(rave::sdk::ConfigReader& config) : options_(kMyOptions.read(config)) {}
//     void reject(const rave::sdk::RejectorCall& call, rave::sdk::RejectorResult& result) override;
//    private:
//     MyOptions options_;
//   };
//
//   RAVE_PLUGIN_LIBRARY(rave::sdk::describe_rejector<MyRejector>("my_rejector", "1.0.0",
//                                                                "one line", kMyOptions))
//
// (rave/sdk/options.hpp: how options are declared, read and listed.)
// What the SDK does at the boundary, so that no plugin has to:
//  - validates the input (NULL pointers, struct sizes, dimensions, mask capacity) and rejects
//    NaN / infinite values and detections at the origin with RAVE_STATUS_INVALID_DATA;
//  - turns the config into typed reads with messages that name the key, what was expected and
//    what was found, and refuses keys the plugin never read;
//  - catches every exception: rave::sdk::Error carries its own status, anything else becomes
//    RAVE_STATUS_INTERNAL_ERROR; the message is kept as the instance's last error;
//  - copies results into the host's size-prefixed structs, writing only the fields that the
//    host's struct_size covers.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rave/plugin.h"
#include "rave/sdk/doppler.hpp"
#include "rave/sdk/options.hpp"

namespace rave::sdk {

// ---------------------------------------------------------------------------------------------
// The C++ face of the two plugin kinds
// ---------------------------------------------------------------------------------------------

struct RejectorCall {
  const rave_detections& detections;  // validated: finite, no point at the origin
  const DopplerProblem& problem;      // unit directions and Doppler, built once by the SDK
  int dimensions;                     // 2 or 3
  std::optional<Eigen::Vector3d> prior;
  uint64_t seed;
  // ABI 1.1 (RAVE_CAPABILITY_ROW_SCALE): one noise scale s_i > 0 [m/s] per detection, or empty.
  std::span<const double> row_scale = {};
  // ABI 1.1 (RAVE_CAPABILITY_HYPOTHESES): the host wants up to this many modes (0: none).
  uint32_t max_hypotheses = 0;
};

// One mode of a rejector's consensus (ABI 1.1), best first in RejectorResult::hypotheses.
struct RejectorMode {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Constant(NAN);  // NaN: unknown
  std::vector<uint32_t> inliers;                                // ascending detection indices
  double score = NAN;           // in the plugin's units, as RejectorResult::score
  double log_likelihood = NAN;  // comparable between the modes of one call
};

struct RejectorResult {
  std::span<uint8_t> inlier_mask;  // one flag per detection, zeroed by the SDK
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  uint32_t iterations = 0;
  uint32_t degenerate_samples = 0;
  rave_termination termination = RAVE_TERMINATION_UNKNOWN;
  bool prior_used = false;
  double score = 0.0;
  // ABI 1.1: at most call.max_hypotheses modes, the first one the velocity and mask above.
  std::vector<RejectorMode> hypotheses;
};

// Refuses a scan with fewer than `needed` detections (RAVE_STATUS_TOO_FEW_DETECTIONS); `fit`
// names what needs them ("minimal sample", "least-squares fit").
inline void require_detections(std::string_view plugin, const RejectorCall& call,
                               std::size_t needed, std::string_view fit) {
  if (call.problem.size() < needed) {
    throw Error(RAVE_STATUS_TOO_FEW_DETECTIONS,
                std::string(plugin) + ": " + std::to_string(call.problem.size()) +
                    " detections, a " + std::to_string(call.dimensions) + "-D " + std::string(fit) +
                    " needs " + std::to_string(needed));
  }
}

struct SolverCall {
  const rave_detections& detections;  // validated
  const DopplerProblem& problem;
  int dimensions;
  std::span<const uint8_t> inlier_mask;  // empty = all detections
  std::span<const double> weights;       // empty = the solver's own choice
  Eigen::Vector3d initial_velocity;
  // ABI 1.1 (RAVE_CAPABILITY_ROW_SCALE): one noise scale s_i > 0 [m/s] per detection, or empty.
  std::span<const double> row_scale = {};

  bool used(std::size_t i) const { return inlier_mask.empty() || inlier_mask[i] != 0; }
};

struct SolverResult {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Constant(NAN);
  uint32_t iterations = 0;
  rave_termination termination = RAVE_TERMINATION_UNKNOWN;
  double final_cost = 0.0;
};

class OutlierRejector {
 public:
  virtual ~OutlierRejector() = default;
  virtual void reject(const RejectorCall& call, RejectorResult& result) = 0;
};

class Solver {
 public:
  virtual ~Solver() = default;
  virtual void solve(const SolverCall& call, SolverResult& result) = 0;
};

// ---------------------------------------------------------------------------------------------
// Boundary machinery (implementation detail of the macros below)
// ---------------------------------------------------------------------------------------------
namespace detail {

// What one rave_plugin_instance handed to the host points at (its `self`): the function table,
// the plugin's C++ object, the message of its last failure and its per-call scratch.
template <class Impl>
struct InstanceState {
  rave_plugin_instance table{};
  std::unique_ptr<Impl> impl;
  std::string last_error;
  DopplerProblem problem;  // rebuilt for every call, its storage kept (one instance per thread)
};

inline void copy_message(rave_create_error* error, const char* message, int32_t entry_index) {
  if (error == nullptr) return;
  if (RAVE_STRUCT_HAS_FIELD(error, rave_create_error, entry_index))
    error->entry_index = entry_index;
  if (error->message != nullptr && error->message_capacity > 0) {
    std::strncpy(error->message, message, error->message_capacity - 1);
    error->message[error->message_capacity - 1] = '\0';
  }
}

inline void check_detections(const rave_detections& d) {
  if (d.struct_size < sizeof(rave_detections)) {
    throw Error(RAVE_STATUS_INVALID_ARGUMENT, "rave_detections.struct_size is too small");
  }
  if (d.count > 0 && (d.x == nullptr || d.y == nullptr || d.z == nullptr || d.doppler == nullptr)) {
    throw Error(RAVE_STATUS_INVALID_ARGUMENT, "a detection array is NULL");
  }
  // Fast pass first, branch-free so that it vectorises: v - v is 0 for a finite v and NaN for a
  // NaN or an infinity, so `bad` ends NaN (or 1 for a detection at the origin) when any value
  // is unusable. Only then the slow pass below finds and names the detection.
  double bad = 0.0;
  const bool has_snr = d.snr != nullptr;
  RAVE_SDK_OMP_SIMD(reduction(+ : bad))
  for (uint32_t i = 0; i < d.count; ++i) {
    const double x = d.x[i], y = d.y[i], z = d.z[i];
    const double snr = has_snr ? d.snr[i] : 0.0;
    bad += (x - x) + (y - y) + (z - z) + (d.doppler[i] - d.doppler[i]) + (snr - snr) +
           (x * x + y * y + z * z == 0.0 ? 1.0 : 0.0);
  }
  if (bad == 0.0) return;
  for (uint32_t i = 0; i < d.count; ++i) {
    const bool finite = std::isfinite(d.x[i]) && std::isfinite(d.y[i]) && std::isfinite(d.z[i]) &&
                        std::isfinite(d.doppler[i]) &&
                        (d.snr == nullptr || std::isfinite(d.snr[i]));
    if (!finite) {
      throw Error(RAVE_STATUS_INVALID_DATA,
                  "detection " + std::to_string(i) + " has a NaN or infinite value");
    }
    // |p|^2 == 0 also catches a point so close to the origin that its direction underflows.
    if (d.x[i] * d.x[i] + d.y[i] * d.y[i] + d.z[i] * d.z[i] == 0.0) {
      throw Error(RAVE_STATUS_INVALID_DATA,
                  "detection " + std::to_string(i) + " is at the origin: it has no direction");
    }
  }
}

inline void check_dimensions(uint32_t dimensions) {
  if (dimensions != 2 && dimensions != 3) {
    throw Error(RAVE_STATUS_INVALID_ARGUMENT,
                "dimensions must be 2 or 3, found " + std::to_string(dimensions));
  }
}

template <class Impl, class Body>
rave_status guarded(rave_plugin_instance* instance, Body&& body) {
  auto* self = static_cast<InstanceState<Impl>*>(instance->self);
  try {
    self->last_error.clear();
    body(*self);
    return RAVE_STATUS_OK;
  } catch (const Error& e) {
    self->last_error = e.what();
    return e.status();
  } catch (const std::exception& e) {
    self->last_error = std::string("internal error: ") + e.what();
    return RAVE_STATUS_INTERNAL_ERROR;
  } catch (...) {
    self->last_error = "internal error: unknown exception";
    return RAVE_STATUS_INTERNAL_ERROR;
  }
}

// The 1.1 row scales of a rejector or solver input, when its struct_size covers them; each must
// be finite and > 0.
template <class Input>
std::span<const double> read_row_scale(const Input* input, uint32_t n) {
  if (!RAVE_STRUCT_HAS_FIELD(input, Input, row_scale) || input->row_scale == nullptr) return {};
  const std::span<const double> scale(input->row_scale, n);
  for (uint32_t i = 0; i < n; ++i) {
    if (!(std::isfinite(scale[i]) && scale[i] > 0.0)) {
      throw Error(RAVE_STATUS_INVALID_DATA,
                  "row_scale " + std::to_string(i) + " is not a finite value > 0");
    }
  }
  return scale;
}

// Copies a rejector's modes into the host's 1.1 arrays (at most hypothesis_capacity; masks only
// when the host gave room for them).
inline void write_hypotheses(const RejectorResult& result, int dims, uint32_t n,
                             rave_rejector_output& output) {
  const auto count = static_cast<uint32_t>(
      std::min<std::size_t>(result.hypotheses.size(), output.hypothesis_capacity));
  for (uint32_t k = 0; k < count; ++k) {
    const RejectorMode& mode = result.hypotheses[k];
    rave_hypothesis& h = output.hypotheses[k];
    h = rave_hypothesis{};
    h.inliers = static_cast<uint32_t>(mode.inliers.size());
    std::fill(std::begin(h.solution), std::end(h.solution), 0.0);
    std::fill(std::begin(h.covariance), std::end(h.covariance), NAN);
    for (int r = 0; r < 3; ++r) {
      h.solution[r] = r < dims ? mode.velocity(r) : 0.0;
      for (int c = 0; c < 3; ++c) {
        h.covariance[3 * r + c] = r < dims && c < dims ? mode.covariance(r, c) : NAN;
      }
    }
    h.score = mode.score;
    h.log_likelihood = mode.log_likelihood;
    if (output.hypothesis_masks != nullptr) {
      uint8_t* mask = output.hypothesis_masks + static_cast<std::size_t>(k) * output.mask_capacity;
      std::fill(mask, mask + n, uint8_t{0});
      for (uint32_t i : mode.inliers) mask[i] = 1;
    }
  }
  output.hypothesis_count = count;
}

template <class Impl>
rave_status reject_entry(rave_plugin_instance* instance, const rave_rejector_input* input,
                         rave_rejector_output* output, rave_rejector_stats* stats) {
  return guarded<Impl>(instance, [&](InstanceState<Impl>& self) {
    Impl& impl = *self.impl;
    if (input == nullptr || output == nullptr || stats == nullptr) {
      throw Error(RAVE_STATUS_INVALID_ARGUMENT, "reject: input, output and stats are required");
    }
    if (input->struct_size < offsetof(rave_rejector_input, seed) + sizeof(uint64_t) ||
        output->struct_size < sizeof(rave_rejector_output) ||
        stats->struct_size < offsetof(rave_rejector_stats, score) + sizeof(double)) {
      throw Error(RAVE_STATUS_INVALID_ARGUMENT, "reject: a struct_size is too small");
    }
    check_dimensions(input->dimensions);
    check_detections(input->detections);
    const uint32_t n = input->detections.count;
    if (output->mask_capacity < n || (n > 0 && output->inlier_mask == nullptr)) {
      throw Error(RAVE_STATUS_INVALID_ARGUMENT,
                  "reject: the inlier mask holds " + std::to_string(output->mask_capacity) +
                      " flags for " + std::to_string(n) + " detections");
    }
    const int dims = static_cast<int>(input->dimensions);
    DopplerProblem& problem = self.problem;
    fill_problem(problem, input->detections, dims);
    std::optional<Eigen::Vector3d> prior;
    if (input->has_prior != 0) {
      prior = Eigen::Vector3d(input->prior_velocity[0], input->prior_velocity[1],
                              dims == 3 ? input->prior_velocity[2] : 0.0);
      if (!prior->allFinite()) prior.reset();
    }
    const uint32_t capacity = RAVE_STRUCT_HAS_FIELD(output, rave_rejector_output, hypothesis_masks)
                                  ? output->hypothesis_capacity
                                  : 0u;
    if (capacity > 0 && output->hypotheses == nullptr) {
      throw Error(RAVE_STATUS_INVALID_ARGUMENT, "reject: hypothesis_capacity > 0 but no array");
    }
    const RejectorCall call{input->detections, problem, dims, prior, input->seed,
                            read_row_scale(input, n), capacity};
    RejectorResult result;
    result.inlier_mask = std::span(output->inlier_mask, n);
    std::fill(result.inlier_mask.begin(), result.inlier_mask.end(), uint8_t{0});
    impl.reject(call, result);
    if (dims == 2) result.velocity.z() = 0.0;
    for (int k = 0; k < 3; ++k) output->velocity[k] = result.velocity(k);
    stats->iterations = result.iterations;
    stats->inliers = static_cast<uint32_t>(std::count_if(
        result.inlier_mask.begin(), result.inlier_mask.end(), [](uint8_t f) { return f != 0; }));
    stats->degenerate_samples = result.degenerate_samples;
    stats->termination = result.termination;
    stats->prior_used = result.prior_used ? 1u : 0u;
    stats->score = result.score;
    if (capacity > 0) write_hypotheses(result, dims, n, *output);
  });
}

template <class Impl>
rave_status solve_entry(rave_plugin_instance* instance, const rave_solver_input* input,
                        rave_solver_output* output, rave_solver_stats* stats) {
  return guarded<Impl>(instance, [&](InstanceState<Impl>& self) {
    Impl& impl = *self.impl;
    if (input == nullptr || output == nullptr || stats == nullptr) {
      throw Error(RAVE_STATUS_INVALID_ARGUMENT, "solve: input, output and stats are required");
    }
    if (input->struct_size < sizeof(rave_solver_input) ||
        output->struct_size < sizeof(rave_solver_output) ||
        stats->struct_size < sizeof(rave_solver_stats)) {
      throw Error(RAVE_STATUS_INVALID_ARGUMENT, "solve: a struct_size is too small");
    }
    check_dimensions(input->dimensions);
    check_detections(input->detections);
    const uint32_t n = input->detections.count;
    const int dims = static_cast<int>(input->dimensions);
    std::span<const uint8_t> mask;
    if (input->inlier_mask != nullptr) mask = std::span(input->inlier_mask, n);
    std::span<const double> weights;
    if (input->weights != nullptr) {
      weights = std::span(input->weights, n);
      for (uint32_t i = 0; i < n; ++i) {
        if (!(std::isfinite(weights[i]) && weights[i] >= 0.0)) {
          throw Error(RAVE_STATUS_INVALID_DATA,
                      "weight " + std::to_string(i) + " is negative, NaN or infinite");
        }
      }
    }
    Eigen::Vector3d initial(input->initial_velocity[0], input->initial_velocity[1],
                            dims == 3 ? input->initial_velocity[2] : 0.0);
    if (!initial.allFinite()) initial.setZero();
    DopplerProblem& problem = self.problem;
    fill_problem(problem, input->detections, dims);
    const SolverCall call{input->detections, problem, dims, mask, weights, initial,
                          read_row_scale(input, n)};
    SolverResult result;
    impl.solve(call, result);
    if (dims == 2) {
      result.velocity.z() = 0.0;
      result.covariance.row(2).setConstant(NAN);
      result.covariance.col(2).setConstant(NAN);
    }
    for (int r = 0; r < 3; ++r) {
      output->velocity[r] = result.velocity(r);
      for (int c = 0; c < 3; ++c) output->covariance[3 * r + c] = result.covariance(r, c);
    }
    stats->iterations = result.iterations;
    stats->termination = result.termination;
    stats->final_cost = result.final_cost;
  });
}

template <class Impl>
const char* last_error_entry(const rave_plugin_instance* instance) {
  return static_cast<const InstanceState<Impl>*>(instance->self)->last_error.c_str();
}

template <class Impl>
void destroy_entry(rave_plugin_instance* instance) {
  delete static_cast<InstanceState<Impl>*>(instance->self);
}

template <class Impl>
rave_status create_entry(const rave_config* config, rave_plugin_instance** out,
                         rave_create_error* error) {
  if (out == nullptr) return RAVE_STATUS_INVALID_ARGUMENT;
  *out = nullptr;
  try {
    ConfigReader reader(config);
    auto instance = std::make_unique<InstanceState<Impl>>();
    instance->impl = std::make_unique<Impl>(reader);
    reader.finish();
    rave_plugin_instance& t = instance->table;
    t.struct_size = sizeof(rave_plugin_instance);
    t.self = instance.get();
    t.last_error = &last_error_entry<Impl>;
    t.destroy = &destroy_entry<Impl>;
    if constexpr (std::is_base_of_v<OutlierRejector, Impl>) t.reject = &reject_entry<Impl>;
    if constexpr (std::is_base_of_v<Solver, Impl>) t.solve = &solve_entry<Impl>;
    *out = &instance.release()->table;
    return RAVE_STATUS_OK;
  } catch (const ConfigError& e) {
    copy_message(error, e.what(), e.entry_index());
    return e.status();
  } catch (const Error& e) {
    copy_message(error, e.what(), -1);
    return e.status();
  } catch (const std::exception& e) {
    copy_message(error, (std::string("internal error: ") + e.what()).c_str(), -1);
    return RAVE_STATUS_INTERNAL_ERROR;
  } catch (...) {
    copy_message(error, "internal error: unknown exception", -1);
    return RAVE_STATUS_INTERNAL_ERROR;
  }
}

}  // namespace detail

namespace detail {

// The descriptor of a plugin of `kind` implemented by Impl, listing the options of `options`.
template <class Impl, class Options>
rave_plugin_descriptor describe(rave_plugin_kind kind, const char* id, const char* version,
                                const char* description, const OptionTable<Options>& options,
                                rave_capabilities capabilities = 0) {
  const std::span<const rave_option_info> info = options.info();
  return {sizeof(rave_plugin_descriptor),
          kind,
          id,
          version,
          description,
          static_cast<uint32_t>(info.size()),
          info.data(),
          &create_entry<Impl>,
          capabilities};
}

}  // namespace detail

// Descriptor of an outlier rejector implemented by Impl (constructible from ConfigReader&),
// listing the options of `options` (which must outlive the library: a namespace-scope table).
template <class Impl, class Options>
rave_plugin_descriptor describe_rejector(const char* id, const char* version,
                                         const char* description,
                                         const OptionTable<Options>& options,
                                         rave_capabilities capabilities = 0) {
  static_assert(std::is_base_of_v<OutlierRejector, Impl>);
  return detail::describe<Impl>(RAVE_PLUGIN_KIND_OUTLIER_REJECTOR, id, version, description,
                                options, capabilities);
}

// Descriptor of a solver implemented by Impl (constructible from ConfigReader&).
template <class Impl, class Options>
rave_plugin_descriptor describe_solver(const char* id, const char* version, const char* description,
                                       const OptionTable<Options>& options,
                                       rave_capabilities capabilities = 0) {
  static_assert(std::is_base_of_v<Solver, Impl>);
  return detail::describe<Impl>(RAVE_PLUGIN_KIND_SOLVER, id, version, description, options,
                                capabilities);
}

// Descriptors of plugins without options.
template <class Impl>
constexpr rave_plugin_descriptor describe_rejector(const char* id, const char* version,
                                                   const char* description) {
  static_assert(std::is_base_of_v<OutlierRejector, Impl>);
  return {sizeof(rave_plugin_descriptor),
          RAVE_PLUGIN_KIND_OUTLIER_REJECTOR,
          id,
          version,
          description,
          0,
          nullptr,
          &detail::create_entry<Impl>};
}

template <class Impl>
constexpr rave_plugin_descriptor describe_solver(const char* id, const char* version,
                                                 const char* description) {
  static_assert(std::is_base_of_v<Solver, Impl>);
  return {
      sizeof(rave_plugin_descriptor), RAVE_PLUGIN_KIND_SOLVER, id, version, description, 0, nullptr,
      &detail::create_entry<Impl>};
}

}  // namespace rave::sdk

// Defines the library's one exported entry, listing the given descriptors.
#define RAVE_PLUGIN_LIBRARY(...)                                                  \
  extern "C" RAVE_PLUGIN_EXPORT const rave_library* rave_plugin_entry(void) {     \
    static const rave_plugin_descriptor descriptors[] = {__VA_ARGS__};            \
    static const rave_library library = {                                         \
        {RAVE_ABI_VERSION_MAJOR, RAVE_ABI_VERSION_MINOR, RAVE_ABI_VERSION_PATCH}, \
        sizeof(rave_library),                                                     \
        static_cast<uint32_t>(sizeof(descriptors) / sizeof(descriptors[0])),      \
        descriptors};                                                             \
    return &library;                                                              \
  }
