// rave/pipeline/pipeline.hpp - one scan through every stage:
//
//   scan -> gate -> zero-velocity -> reject (plugin) -> solve (plugin) -> feasibility filter
//
// The last accepted estimate warm-starts the next scan: it is the rejector's prior and the
// solver's initial value. A Pipeline owns one instance of each plugin and is not thread-safe;
// run one Pipeline per thread.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rave/config.hpp"
#include "rave/loader.hpp"
#include "rave/pipeline/feasibility_filter.hpp"
#include "rave/plugins/client.hpp"
#include "rave/scan.hpp"

namespace rave {

enum class EstimateStatus { ok, zero_velocity, rejected, failed };

const char* status_name(EstimateStatus status);

// Whether a scan's estimate is given out (and scored): ok, or a detected standstill.
constexpr bool is_emitted(EstimateStatus status) {
  return status == EstimateStatus::ok || status == EstimateStatus::zero_velocity;
}

struct ScanEstimate {
  double stamp = 0.0;
  EstimateStatus status = EstimateStatus::failed;
  int dimensions = 3;
  // NaN when failed. vz = 0 in 2-D. For `rejected`, the estimate the filter refused.
  Eigen::Vector3d velocity = Eigen::Vector3d::Constant(NAN);
  // NaN where z is involved in 2-D, or when failed.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Constant(NAN);
  uint32_t points = 0;   // detections in the input scan
  uint32_t gated = 0;    // detections that passed the gate
  uint32_t inliers = 0;  // detections the solver used
  double runtime_us = 0.0;
  std::string failure;  // why, when failed

  bool has_rejector_stats = false;
  rave_rejector_stats rejector{};
  bool has_solver_stats = false;
  rave_solver_stats solver{};
  // Per input detection: 1 when it was an inlier of the final estimate.
  std::vector<uint8_t> inlier_mask;

  bool emitted() const {
    return status == EstimateStatus::ok || status == EstimateStatus::zero_velocity;
  }
};

class Pipeline {
 public:
  // Creates the plugin instances named by the config. Throws InputError (a bad plugin option
  // names the config file and line).
  Pipeline(const Config& config, const PluginRegistry& registry);

  // `scan_index` selects the scan's random stream: the result does not depend on which thread
  // or in which order scans are processed, only on the preceding accepted estimates.
  ScanEstimate process(const Scan& scan, uint64_t scan_index);

  // Forgets the filter window and the warm start (a new sequence).
  void reset() { filter_.reset(); }

  const PipelineOptions& options() const { return options_; }

 private:
  // The steps of one scan, in order; each throws ScanFailure (pipeline.cpp) to end it `failed`.
  void run_stages(const Scan& scan, uint64_t scan_index, ScanEstimate& out);
  void gate(const Scan& scan, int dims, ScanEstimate& out);
  void report_standstill(const Scan& scan, int dims, ScanEstimate& out);
  void reject_outliers(int dims, uint64_t scan_index, const std::optional<Eigen::Vector3d>& prior,
                       ScanEstimate& out);
  void check_inlier_geometry(int dims) const;
  void solve_on_inliers(int dims, const std::optional<Eigen::Vector3d>& prior, ScanEstimate& out);
  void report_solution(const Scan& scan, int dims, ScanEstimate& out);

  PipelineOptions options_;
  PluginInstance rejector_;
  PluginInstance solver_;
  FeasibilityFilter filter_;
  // Scratch reused across scans so that the steady state allocates nothing.
  Scan gated_;
  std::vector<uint32_t> gated_index_;
  RejectResult rejection_;
  SolveResult solution_;
  std::vector<double> scratch_;
};

}  // namespace rave
