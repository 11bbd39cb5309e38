// A plugin library as a plugin built for ABI 1.0 is: its descriptors end at `create` (no
// `capabilities`, so its array has the 1.0 stride), it reports ABI 1.0.0, and it reads and
// writes only the 1.0 fields of the host's structs. Written against the raw C ABI (the SDK is
// 1.1), with two plugins so that the host must step through the descriptors at their own size:
//   abi_1_0_all  a rejector that keeps every detection (least squares on all of them)
//   abi_1_0_ls   a least-squares solver
// It must pass `rave plugin-check` (the 1.1 checks see that it announces nothing), load in the
// host, and be refused a linear model by the client with a clear PluginError.
#include <Eigen/Core>
#include <Eigen/LU>  // the fixed-size inverse
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "rave/plugin.h"

namespace {

// rave_plugin_descriptor of ABI 1.0.
struct DescriptorV1_0 {
  uint32_t struct_size;
  rave_plugin_kind kind;
  const char* id;
  const char* version;
  const char* description;
  uint32_t option_count;
  const rave_option_info* options;
  rave_status (*create)(const rave_config*, rave_plugin_instance**, rave_create_error*);
};
static_assert(sizeof(DescriptorV1_0) == offsetof(rave_plugin_descriptor, capabilities));

// The 1.0 sizes a 1.0 plugin checks the host's structs against.
constexpr std::size_t kRejectorInput = offsetof(rave_rejector_input, seed) + sizeof(uint64_t);
constexpr std::size_t kRejectorOutput = offsetof(rave_rejector_output, velocity) + 3 * 8;
constexpr std::size_t kSolverInput = offsetof(rave_solver_input, initial_velocity) + 3 * 8;
constexpr std::size_t kSolverOutput = offsetof(rave_solver_output, covariance) + 9 * 8;

struct State {
  rave_plugin_instance table{};
  std::string error;
};

rave_status fail(rave_plugin_instance* instance, rave_status status, const std::string& why) {
  static_cast<State*>(instance->self)->error = why;
  return status;
}

// Least squares on the flagged detections (all when mask == NULL): velocity and covariance.
rave_status least_squares(rave_plugin_instance* self, uint32_t dims, const rave_detections& d,
                          const uint8_t* mask, double velocity[3], double covariance[9]) {
  if (dims != 2 && dims != 3) return fail(self, RAVE_STATUS_INVALID_ARGUMENT, "dimensions");
  if (d.count > 0 && (d.x == nullptr || d.y == nullptr || d.z == nullptr || d.doppler == nullptr))
    return fail(self, RAVE_STATUS_INVALID_ARGUMENT, "a detection array is NULL");
  const int n = static_cast<int>(dims);
  Eigen::Matrix3d hth = Eigen::Matrix3d::Zero();
  Eigen::Vector3d htb = Eigen::Vector3d::Zero();
  uint32_t used = 0;
  for (uint32_t i = 0; i < d.count; ++i) {
    const Eigen::Vector3d p(d.x[i], d.y[i], d.z[i]);
    if (!p.allFinite() || !std::isfinite(d.doppler[i]) ||
        (d.snr != nullptr && !std::isfinite(d.snr[i])) || p.squaredNorm() == 0.0) {
      return fail(self, RAVE_STATUS_INVALID_DATA, "detection " + std::to_string(i) + " unusable");
    }
    if (mask != nullptr && mask[i] == 0) continue;
    Eigen::Vector3d r = p / p.norm();
    if (n == 2) r.z() = 0.0;
    hth += r * r.transpose();
    htb -= d.doppler[i] * r;
    ++used;
  }
  if (used < dims) return fail(self, RAVE_STATUS_TOO_FEW_DETECTIONS, "too few detections");
  // Fixed-size inverses (cofactors) and the Frobenius-norm condition number, which bounds the
  // 2-norm one from above: a dynamic-size eigen solver and LU made this small library take 17 s
  // to compile (33 s under the sanitizers). In 2-D the third row and column stay zero.
  Eigen::Matrix3d inverse = Eigen::Matrix3d::Zero();
  double condition = NAN;
  if (n == 2) {
    const Eigen::Matrix2d block = hth.topLeftCorner<2, 2>();
    const Eigen::Matrix2d block_inverse = block.inverse();
    inverse.topLeftCorner<2, 2>() = block_inverse;
    condition = block.norm() * block_inverse.norm();
  } else {
    inverse = hth.inverse();
    condition = hth.norm() * inverse.norm();
  }
  if (!(condition < 1e8))
    return fail(self, RAVE_STATUS_DEGENERATE, "the directions do not span the velocity space");
  const Eigen::Vector3d v = inverse * htb;
  double squares = 0.0;
  for (uint32_t i = 0; i < d.count; ++i) {
    if (mask != nullptr && mask[i] == 0) continue;
    const Eigen::Vector3d p(d.x[i], d.y[i], d.z[i]);
    const Eigen::Vector3d r = p / p.norm();
    double e = d.doppler[i];
    for (int k = 0; k < n; ++k) e += r(k) * v(k);  // not head(n): a false -Warray-bounds in GCC 12
    squares += e * e;
  }
  const double sigma2 = used > dims ? squares / (used - dims) : NAN;
  for (int r = 0; r < 3; ++r) {
    velocity[r] = r < n ? v(r) : 0.0;
    for (int c = 0; c < 3; ++c)
      covariance[3 * r + c] = r < n && c < n ? sigma2 * inverse(r, c) : NAN;
  }
  return RAVE_STATUS_OK;
}

rave_status reject(rave_plugin_instance* self, const rave_rejector_input* in,
                   rave_rejector_output* out, rave_rejector_stats* stats) {
  static_cast<State*>(self->self)->error.clear();
  if (in == nullptr || out == nullptr || stats == nullptr || in->struct_size < kRejectorInput ||
      out->struct_size < kRejectorOutput || stats->struct_size < sizeof(rave_rejector_stats))
    return fail(self, RAVE_STATUS_INVALID_ARGUMENT, "a NULL or too small struct");
  const rave_detections& d = in->detections;
  if (out->mask_capacity < d.count || (d.count > 0 && out->inlier_mask == nullptr))
    return fail(self, RAVE_STATUS_INVALID_ARGUMENT, "the mask is too small");
  double covariance[9];
  const rave_status status =
      least_squares(self, in->dimensions, d, nullptr, out->velocity, covariance);
  if (status != RAVE_STATUS_OK) return status;
  std::memset(out->inlier_mask, 1, d.count);
  stats->iterations = 0;
  stats->inliers = d.count;
  stats->degenerate_samples = 0;
  stats->termination = RAVE_TERMINATION_ALL_INLIERS;
  stats->prior_used = 0;
  stats->score = 0.0;
  return RAVE_STATUS_OK;
}

rave_status solve(rave_plugin_instance* self, const rave_solver_input* in, rave_solver_output* out,
                  rave_solver_stats* stats) {
  static_cast<State*>(self->self)->error.clear();
  if (in == nullptr || out == nullptr || stats == nullptr || in->struct_size < kSolverInput ||
      out->struct_size < kSolverOutput || stats->struct_size < sizeof(rave_solver_stats))
    return fail(self, RAVE_STATUS_INVALID_ARGUMENT, "a NULL or too small struct");
  const rave_status status = least_squares(self, in->dimensions, in->detections, in->inlier_mask,
                                           out->velocity, out->covariance);
  if (status != RAVE_STATUS_OK) return status;
  stats->iterations = 0;
  stats->termination = RAVE_TERMINATION_CLOSED_FORM;
  stats->final_cost = 0.0;
  return RAVE_STATUS_OK;
}

const char* last_error(const rave_plugin_instance* self) {
  return static_cast<const State*>(self->self)->error.c_str();
}

void destroy(rave_plugin_instance* self) { delete static_cast<State*>(self->self); }

template <rave_plugin_kind Kind>
rave_status create(const rave_config* config, rave_plugin_instance** out,
                   rave_create_error* error) {
  if (out == nullptr) return RAVE_STATUS_INVALID_ARGUMENT;
  *out = nullptr;
  if (config != nullptr && config->entry_count > 0) {  // no options at all
    if (error != nullptr && error->message != nullptr && error->message_capacity > 0) {
      std::snprintf(error->message, error->message_capacity, "unknown key '%s'",
                    config->entries[0].key);
      error->entry_index = 0;
    }
    return RAVE_STATUS_INVALID_CONFIG;
  }
  auto* state = new State;
  rave_plugin_instance& t = state->table;
  t.struct_size = sizeof(rave_plugin_instance);
  t.self = state;
  t.last_error = &last_error;
  t.destroy = &destroy;
  if (Kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR) t.reject = &reject;
  if (Kind == RAVE_PLUGIN_KIND_SOLVER) t.solve = &solve;
  *out = &t;
  return RAVE_STATUS_OK;
}

const DescriptorV1_0 kDescriptors[] = {
    {sizeof(DescriptorV1_0), RAVE_PLUGIN_KIND_OUTLIER_REJECTOR, "abi_1_0_all", "1.0.0",
     "an ABI 1.0 rejector that keeps every detection", 0, nullptr,
     &create<RAVE_PLUGIN_KIND_OUTLIER_REJECTOR>},
    {sizeof(DescriptorV1_0), RAVE_PLUGIN_KIND_SOLVER, "abi_1_0_ls", "1.0.0",
     "an ABI 1.0 least-squares solver", 0, nullptr, &create<RAVE_PLUGIN_KIND_SOLVER>},
};

const rave_library kLibrary = {{1, 0, 0},
                               sizeof(rave_library),
                               2,
                               reinterpret_cast<const rave_plugin_descriptor*>(kDescriptors)};

}  // namespace

extern "C" RAVE_PLUGIN_EXPORT const rave_library* rave_plugin_entry(void) { return &kLibrary; }
