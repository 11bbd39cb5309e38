// rave/pipeline/pipeline.hpp - one scan through every stage:
//
//   scan -> gate -> zero-velocity -> noise scales -> reject (plugin) -> mode selection
//        -> solve (plugin) -> feasibility filter -> output (per scan or filtered)
//
// The noise scales ([noise], rave/pipeline/noise_model.hpp) and the mode selection ([selection],
// rave/pipeline/mode_selection.hpp) are off by default (the paper's pipeline): then the rejector
// is asked for one answer without scales and the solver refines it, exactly as before ABI 1.1.
// With [selection] the rejector is asked for several distinct modes and a motion model chooses
// one (or refuses the scan: `rejected`, the reason in `failure`); its prediction is the prior.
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
#include "rave/pipeline/mode_selection.hpp"
#include "rave/pipeline/noise_model.hpp"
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

  // Forgets the filter window, the motion model and the warm start (a new sequence).
  void reset() {
    filter_.reset();
    selector_.reset();
    noise_estimator_.reset();
  }

  const PipelineOptions& options() const { return options_; }

 private:
  // The steps of one scan, in order; each throws ScanFailure (pipeline.cpp) to end it `failed`.
  void run_stages(const Scan& scan, uint64_t scan_index, ScanEstimate& out);
  void gate(const Scan& scan, int dims, ScanEstimate& out);
  bool choose_mode(double stamp, ScanEstimate& out);
  void report_standstill(const Scan& scan, int dims, ScanEstimate& out);
  std::optional<Eigen::Vector3d> warm_start(int dims);
  void compute_noise_scales(const std::optional<Eigen::Vector3d>& prior);
  void reject_outliers(int dims, uint64_t scan_index, const std::optional<Eigen::Vector3d>& prior,
                       ScanEstimate& out);
  bool choose_mode(const Scan& scan, ScanEstimate& out);
  void collect_modes();
  void check_inlier_geometry(int dims) const;
  void solve_on_inliers(int dims, const std::optional<Eigen::Vector3d>& prior, ScanEstimate& out);
  void report_solution(const Scan& scan, int dims, ScanEstimate& out);
  void report_filtered(int dims, ScanEstimate& out) const;
  void learn_noise(int dims, const ScanEstimate& out);

  PipelineOptions options_;
  PluginInstance rejector_;
  PluginInstance solver_;
  FeasibilityFilter filter_;
  std::optional<ModeSelector> selector_;  // with [selection], made for the first scan's dims
  int selector_dims_ = 0;
  std::optional<NoiseEstimator> noise_estimator_;  // with [noise] estimate = true
  ModeChoice choice_;                              // of the current scan, with [selection]
  // The inliers and velocity the solver refines: the rejector's answer, or the chosen mode's.
  BorrowedArray<uint8_t> chosen_mask_;
  Eigen::Vector3d chosen_velocity_ = Eigen::Vector3d::Zero();
  uint32_t chosen_inliers_ = 0;
  // Scratch reused across scans so that the steady state allocates nothing.
  Scan gated_;
  std::vector<uint32_t> gated_index_;
  RejectResult rejection_;
  SolveResult solution_;
  std::vector<double> scratch_;
  std::vector<double> row_scale_;  // with [noise]
  std::vector<Mode> modes_;        // with [selection]
};

}  // namespace rave
