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
//    host's struct_size covers;
//  - ABI 1.1: reads a linear model into the call's problem (only for a class that announces
//    RAVE_CAPABILITY_LINEAR_MODEL, see capabilities_of), the row scales, the prior's or start's n
//    values and the hypothesis capacity; writes `solution`, `solution_covariance` and the
//    hypotheses; puts the class's capabilities into its descriptor. A 1.0 host's smaller structs
//    are accepted (the 1.1 fields are then absent).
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

// What a plugin class announces beyond ABI 1.0 (rave_capabilities, see plugin.h "ABI 1.1"):
//
//   class MyRejector final : public rave::sdk::OutlierRejector {
//    public:
//     static constexpr rave_capabilities capabilities = RAVE_CAPABILITY_LINEAR_MODEL;
//     ...
//
// describe_rejector / describe_solver copy it into the descriptor, and the boundary refuses a
// model to a class that does not announce LINEAR_MODEL (the host never sends one; a class
// written for the Doppler model would misread it). Without the member: 0, a 1.0 plugin.
template <class Impl>
constexpr rave_capabilities capabilities_of() {
  if constexpr (requires { Impl::capabilities; }) {
    return static_cast<rave_capabilities>(Impl::capabilities);
  } else {
    return 0u;
  }
}

struct RejectorCall {
  const rave_detections& detections;  // validated: finite, no point at the origin
  // Unit directions and Doppler, built once by the SDK; with a linear model (ABI 1.1,
  // problem.has_model()) also its rows, and `doppler` holds its measurements.
  const DopplerProblem& problem;
  int dimensions;                        // 2 or 3 (of the radar; a model has its own unknowns)
  std::optional<Eigen::Vector3d> prior;  // without a model only
  uint64_t seed;
  // ABI 1.1
  std::optional<Solution> prior_solution;  // with a model: the prior's n values
  std::span<const double> row_scale;       // one s_i > 0 per detection, or empty: none given
  uint32_t hypothesis_capacity = 0;        // modes the host takes (0: only the 1.0 fields)

  bool has_model() const { return problem.has_model(); }
  // The number of unknowns: the model's n, else `dimensions`.
  int unknowns() const { return problem.columns(); }
};

// One mode of a rejector's answer (ABI 1.1, RAVE_CAPABILITY_HYPOTHESES), best first in
// RejectorResult::hypotheses. The first mode is the result itself: the boundary writes its
// solution, inlier count and mask from the result's own fields (velocity or solution,
// inlier_mask), so that it always equals the 1.0 fields; only its covariance, score and
// log-likelihood are read from here.
struct HypothesisResult {
  Solution solution;          // the velocity (3 values, vz = 0 in 2-D) or the model's n
  SolutionMatrix covariance;  // as solution, or empty: unknown (written as NaN)
  uint32_t inliers = 0;
  double score = NAN;           // the plugin's units, as RejectorResult::score
  double log_likelihood = NAN;  // comparable between the modes of one call
  std::vector<uint8_t> mask;    // one flag per detection, or empty: not kept (see below)
};

struct RejectorResult {
  std::span<uint8_t> inlier_mask;  // one flag per detection, zeroed by the SDK
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  uint32_t iterations = 0;
  uint32_t degenerate_samples = 0;
  rave_termination termination = RAVE_TERMINATION_UNKNOWN;
  bool prior_used = false;
  double score = 0.0;
  // ABI 1.1
  Solution solution;  // with a model: its n values (the velocity is then not used)
  // At most RejectorCall::hypothesis_capacity modes are written (the rest are dropped). When the
  // host asks for masks, modes are written up to the first one after mode 0 without a mask.
  std::vector<HypothesisResult> hypotheses;

  // The estimate of the call's problem: a velocity, or a model's n values.
  void set_estimate(const Eigen::Vector3d& v) { velocity = v; }
  void set_estimate(const Solution& x) { solution = x; }
};

// Refuses a scan with fewer than `needed` detections (RAVE_STATUS_TOO_FEW_DETECTIONS); `fit`
// names what needs them ("minimal sample", "least-squares fit").
inline void require_detections(std::string_view plugin, const RejectorCall& call,
                               std::size_t needed, std::string_view fit) {
  if (call.problem.size() < needed) {
    const std::string problem = call.has_model()
                                    ? std::to_string(call.unknowns()) + "-unknown model's "
                                    : std::to_string(call.dimensions) + "-D ";
    throw Error(RAVE_STATUS_TOO_FEW_DETECTIONS, std::string(plugin) + ": " +
                                                    std::to_string(call.problem.size()) +
                                                    " detections, a " + problem + std::string(fit) +
                                                    " needs " + std::to_string(needed));
  }
}

struct SolverCall {
  const rave_detections& detections;  // validated
  const DopplerProblem& problem;      // with a model (ABI 1.1) also its rows, as in RejectorCall
  int dimensions;
  std::span<const uint8_t> inlier_mask;  // empty = all detections
  std::span<const double> weights;       // empty = the solver's own choice
  Eigen::Vector3d initial_velocity;      // without a model
  // ABI 1.1
  Solution initial_solution;          // with a model: the start's n values (0 when not given)
  std::span<const double> row_scale;  // one s_i > 0 per detection, or empty: none given

  bool used(std::size_t i) const { return inlier_mask.empty() || inlier_mask[i] != 0; }
  bool has_model() const { return problem.has_model(); }
  int unknowns() const { return problem.columns(); }
};

struct SolverResult {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Constant(NAN);
  uint32_t iterations = 0;
  rave_termination termination = RAVE_TERMINATION_UNKNOWN;
  double final_cost = 0.0;
  // ABI 1.1, with a model: its n values and their n x n covariance (empty: all NaN, unknown).
  Solution solution;
  SolutionMatrix solution_covariance;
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

// The 1.1 inputs common to reject and solve. A model goes into `problem` (after the check that
// Impl announces LINEAR_MODEL: the host never sends one otherwise) and the row scales are
// checked finite and > 0; a struct_size that does not cover the 1.1 fields (a 1.0 host) leaves
// them absent.
template <class Impl>
void fill_call_problem(DopplerProblem& problem, const rave_detections& detections, int dims,
                       const rave_linear_model* model) {
  if (model == nullptr) {
    fill_problem(problem, detections, dims);
    return;
  }
  if ((capabilities_of<Impl>() & RAVE_CAPABILITY_LINEAR_MODEL) == 0) {
    throw Error(RAVE_STATUS_INVALID_ARGUMENT,
                "a linear model was given to a plugin that does not announce "
                "RAVE_CAPABILITY_LINEAR_MODEL");
  }
  const uint32_t count = detections.count;
  if (model->struct_size < sizeof(rave_linear_model) || model->unknowns < 1 ||
      model->unknowns > RAVE_MAX_UNKNOWNS || model->count != count ||
      (count > 0 && (model->rows == nullptr || model->measurements == nullptr))) {
    throw Error(RAVE_STATUS_INVALID_ARGUMENT,
                "the linear model is malformed (struct_size, unknowns " +
                    std::to_string(model->unknowns) + " not in 1.." +
                    std::to_string(RAVE_MAX_UNKNOWNS) + ", " + std::to_string(model->count) +
                    " rows for " + std::to_string(count) + " detections, or a NULL array)");
  }
  for (uint32_t i = 0; i < count; ++i) {
    bool finite = std::isfinite(model->measurements[i]);
    for (uint32_t k = 0; k < model->unknowns; ++k) {
      finite = finite && std::isfinite(model->rows[std::size_t{i} * model->unknowns + k]);
    }
    if (!finite) {
      throw Error(RAVE_STATUS_INVALID_DATA,
                  "row " + std::to_string(i) + " of the linear model has a NaN or infinite value");
    }
  }
  fill_model_problem(problem, detections, dims, *model);
}

inline std::span<const double> checked_row_scale(const double* row_scale, uint32_t count) {
  if (row_scale == nullptr) return {};
  for (uint32_t i = 0; i < count; ++i) {
    if (!(std::isfinite(row_scale[i]) && row_scale[i] > 0.0)) {
      throw Error(RAVE_STATUS_INVALID_DATA,
                  "row_scale " + std::to_string(i) +
                      " is not a finite value > 0: " + std::to_string(row_scale[i]));
    }
  }
  return std::span(row_scale, count);
}

// n values of a host array (a prior or a start) as a Solution; nullopt when one is not finite.
inline std::optional<Solution> finite_solution(const double* values, int n) {
  Solution x = Eigen::Map<const Eigen::VectorXd>(values, n);
  if (!x.allFinite()) return std::nullopt;
  return x;
}

// The 1.1 outputs of a rejector: the model's solution and the hypotheses (at most the capacity;
// mode 0 from the result's own fields, see HypothesisResult).
inline void write_hypotheses(const RejectorCall& call, const RejectorResult& result,
                             uint32_t inliers, rave_rejector_output& output) {
  output.hypothesis_count = 0;
  if (output.hypothesis_capacity == 0 || output.hypotheses == nullptr) return;
  const int n = call.has_model() ? call.unknowns() : 3;
  const std::size_t count = call.problem.size();
  const uint32_t modes = static_cast<uint32_t>(
      std::min<std::size_t>(result.hypotheses.size(), output.hypothesis_capacity));
  for (uint32_t k = 0; k < modes; ++k) {
    const HypothesisResult& h = result.hypotheses[k];
    const bool wants_mask = output.hypothesis_masks != nullptr;
    if (wants_mask && k > 0 && h.mask.size() != count) break;
    rave_hypothesis& out = output.hypotheses[k];
    out = rave_hypothesis{};
    const Solution solution = k > 0              ? h.solution
                              : call.has_model() ? result.solution
                                                 : Solution(Eigen::Vector3d(result.velocity));
    std::fill(std::begin(out.solution), std::end(out.solution), 0.0);
    std::fill(std::begin(out.covariance), std::end(out.covariance), NAN);
    for (int r = 0; r < n && r < solution.size(); ++r) {
      out.solution[r] = solution(r);
      for (int c = 0; c < n; ++c) {
        if (r < h.covariance.rows() && c < h.covariance.cols()) {
          out.covariance[n * r + c] = h.covariance(r, c);
        }
      }
    }
    if (!call.has_model() && call.dimensions == 2) out.solution[2] = 0.0;
    out.inliers = k == 0 ? inliers : h.inliers;
    out.score = h.score;
    out.log_likelihood = h.log_likelihood;
    if (wants_mask) {
      uint8_t* mask = output.hypothesis_masks + std::size_t{k} * output.mask_capacity;
      if (k == 0) {
        std::copy(result.inlier_mask.begin(), result.inlier_mask.end(), mask);
      } else {
        std::copy(h.mask.begin(), h.mask.end(), mask);
      }
    }
    output.hypothesis_count = k + 1;
  }
}

template <class Impl>
rave_status reject_entry(rave_plugin_instance* instance, const rave_rejector_input* input,
                         rave_rejector_output* output, rave_rejector_stats* stats) {
  return guarded<Impl>(instance, [&](InstanceState<Impl>& self) {
    Impl& impl = *self.impl;
    if (input == nullptr || output == nullptr || stats == nullptr) {
      throw Error(RAVE_STATUS_INVALID_ARGUMENT, "reject: input, output and stats are required");
    }
    // The 1.0 sizes are enough; the 1.1 fields are read and written only when covered.
    if (input->struct_size < offsetof(rave_rejector_input, seed) + sizeof(uint64_t) ||
        output->struct_size < offsetof(rave_rejector_output, velocity) + sizeof(double[3]) ||
        stats->struct_size < offsetof(rave_rejector_stats, score) + sizeof(double)) {
      throw Error(RAVE_STATUS_INVALID_ARGUMENT, "reject: a struct_size is too small");
    }
    const bool input_1_1 = RAVE_STRUCT_HAS_FIELD(input, rave_rejector_input, prior_solution);
    const bool output_1_1 = RAVE_STRUCT_HAS_FIELD(output, rave_rejector_output, hypothesis_masks);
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
    fill_call_problem<Impl>(problem, input->detections, dims, input_1_1 ? input->model : nullptr);
    std::optional<Eigen::Vector3d> prior;
    std::optional<Solution> prior_solution;
    if (input->has_prior != 0 && problem.has_model()) {
      prior_solution = finite_solution(input->prior_solution, problem.unknowns);
    } else if (input->has_prior != 0) {
      prior = Eigen::Vector3d(input->prior_velocity[0], input->prior_velocity[1],
                              dims == 3 ? input->prior_velocity[2] : 0.0);
      if (!prior->allFinite()) prior.reset();
    }
    const RejectorCall call{input->detections,
                            problem,
                            dims,
                            prior,
                            input->seed,
                            prior_solution,
                            checked_row_scale(input_1_1 ? input->row_scale : nullptr, n),
                            output_1_1 ? output->hypothesis_capacity : 0u};
    RejectorResult result;
    result.inlier_mask = std::span(output->inlier_mask, n);
    std::fill(result.inlier_mask.begin(), result.inlier_mask.end(), uint8_t{0});
    if (problem.has_model()) result.solution = Solution::Zero(problem.unknowns);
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
    if (!output_1_1) return;
    for (int k = 0; k < problem.unknowns; ++k) output->solution[k] = result.solution(k);
    write_hypotheses(call, result, stats->inliers, *output);
  });
}

// The solver's answer into the host's output: the velocity and its 3x3 covariance (NaN where z
// is involved in 2-D), and with a model (ABI 1.1) the n values and their n x n covariance.
inline void write_solver_output(const SolverCall& call, SolverResult& result,
                                rave_solver_output& output) {
  if (call.dimensions == 2) {
    result.velocity.z() = 0.0;
    result.covariance.row(2).setConstant(NAN);
    result.covariance.col(2).setConstant(NAN);
  }
  for (int r = 0; r < 3; ++r) {
    output.velocity[r] = result.velocity(r);
    for (int c = 0; c < 3; ++c) output.covariance[3 * r + c] = result.covariance(r, c);
  }
  if (!call.has_model() ||
      !RAVE_STRUCT_HAS_FIELD(&output, rave_solver_output, solution_covariance)) {
    return;
  }
  const int n = call.unknowns();
  const bool has_covariance =
      result.solution_covariance.rows() == n && result.solution_covariance.cols() == n;
  for (int r = 0; r < n; ++r) {
    output.solution[r] = result.solution(r);
    for (int c = 0; c < n; ++c) {
      output.solution_covariance[n * r + c] =
          has_covariance ? result.solution_covariance(r, c) : NAN;
    }
  }
}

template <class Impl>
rave_status solve_entry(rave_plugin_instance* instance, const rave_solver_input* input,
                        rave_solver_output* output, rave_solver_stats* stats) {
  return guarded<Impl>(instance, [&](InstanceState<Impl>& self) {
    Impl& impl = *self.impl;
    if (input == nullptr || output == nullptr || stats == nullptr) {
      throw Error(RAVE_STATUS_INVALID_ARGUMENT, "solve: input, output and stats are required");
    }
    // The 1.0 sizes are enough; the 1.1 fields are read and written only when covered.
    if (input->struct_size < offsetof(rave_solver_input, initial_velocity) + sizeof(double[3]) ||
        output->struct_size < offsetof(rave_solver_output, covariance) + sizeof(double[9]) ||
        stats->struct_size < sizeof(rave_solver_stats)) {
      throw Error(RAVE_STATUS_INVALID_ARGUMENT, "solve: a struct_size is too small");
    }
    const bool input_1_1 = RAVE_STRUCT_HAS_FIELD(input, rave_solver_input, initial_solution);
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
    fill_call_problem<Impl>(problem, input->detections, dims, input_1_1 ? input->model : nullptr);
    Solution initial_solution;
    if (problem.has_model()) {
      initial_solution = finite_solution(input->initial_solution, problem.unknowns)
                             .value_or(Solution::Zero(problem.unknowns));
    }
    const SolverCall call{input->detections,
                          problem,
                          dims,
                          mask,
                          weights,
                          initial,
                          initial_solution,
                          checked_row_scale(input_1_1 ? input->row_scale : nullptr, n)};
    SolverResult result;
    if (problem.has_model()) result.solution = initial_solution;
    impl.solve(call, result);
    write_solver_output(call, result, *output);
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
                                const char* description, const OptionTable<Options>& options) {
  const std::span<const rave_option_info> info = options.info();
  return {sizeof(rave_plugin_descriptor),
          kind,
          id,
          version,
          description,
          static_cast<uint32_t>(info.size()),
          info.data(),
          &create_entry<Impl>,
          capabilities_of<Impl>()};
}

}  // namespace detail

// Descriptor of an outlier rejector implemented by Impl (constructible from ConfigReader&),
// listing the options of `options` (which must outlive the library: a namespace-scope table).
template <class Impl, class Options>
rave_plugin_descriptor describe_rejector(const char* id, const char* version,
                                         const char* description,
                                         const OptionTable<Options>& options) {
  static_assert(std::is_base_of_v<OutlierRejector, Impl>);
  return detail::describe<Impl>(RAVE_PLUGIN_KIND_OUTLIER_REJECTOR, id, version, description,
                                options);
}

// Descriptor of a solver implemented by Impl (constructible from ConfigReader&).
template <class Impl, class Options>
rave_plugin_descriptor describe_solver(const char* id, const char* version, const char* description,
                                       const OptionTable<Options>& options) {
  static_assert(std::is_base_of_v<Solver, Impl>);
  return detail::describe<Impl>(RAVE_PLUGIN_KIND_SOLVER, id, version, description, options);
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
          &detail::create_entry<Impl>,
          capabilities_of<Impl>()};
}

template <class Impl>
constexpr rave_plugin_descriptor describe_solver(const char* id, const char* version,
                                                 const char* description) {
  static_assert(std::is_base_of_v<Solver, Impl>);
  return {
      sizeof(rave_plugin_descriptor), RAVE_PLUGIN_KIND_SOLVER, id, version, description, 0, nullptr,
      &detail::create_entry<Impl>,    capabilities_of<Impl>()};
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
