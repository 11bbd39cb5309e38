// rave/io/estimates_csv.hpp - the estimates file: one row per input scan.
//
// Header: stamp,vx,vy,vz,status,points,inliers,sigma_vx,sigma_vy,sigma_vz,runtime_us
// status is ok, zero_velocity, rejected (by the feasibility filter; the refused estimate is
// written) or failed (velocity columns empty). In 2-D, vz is 0 and sigma_vz is empty: vz is not
// observable. With statistics, columns of each stage's statistics follow.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rave/pipeline/pipeline.hpp"

namespace rave::io {

struct EstimateColumns {
  bool stats = false;  // add the rejector and solver statistics columns
};

std::string estimates_header(const EstimateColumns& columns);
std::string format_estimate(const ScanEstimate& e, const EstimateColumns& columns);

// One estimate as read back for scoring.
struct EstimateRow {
  double stamp = 0.0;
  EstimateStatus status = EstimateStatus::failed;
  Eigen::Vector3d velocity = Eigen::Vector3d::Constant(NAN);
  bool vz_observable = true;  // false when sigma_vz is empty (a 2-D estimate)
  Eigen::Vector3d sigma = Eigen::Vector3d::Constant(NAN);  // NaN where the column is empty
};

// An estimate as its row reads back, before the file's rounding to 6 digits.
EstimateRow estimate_row(const ScanEstimate& e);

// The status named as in the file (status_name's spelling); nullopt for any other text.
std::optional<EstimateStatus> parse_status(std::string_view name);

std::vector<EstimateRow> read_estimates_csv(const std::filesystem::path& file);

}  // namespace rave::io
