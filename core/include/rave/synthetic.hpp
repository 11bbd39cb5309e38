// rave/synthetic.hpp - synthetic radar scans with known velocity and inlier labels.
//
// Shared by the tests and the benchmarks so that both measure the same problems. Every random
// draw comes from sdk::SplitMix64 seeded by `seed`: the same spec gives the same scan, bit for
// bit, on any platform.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "rave/scan.hpp"

namespace rave::synthetic {

enum class OutlierModel {
  random_doppler,  // each outlier's Doppler uniform in [-max_outlier_doppler, max_outlier_doppler]
  coherent_mover,  // all outliers on one object moving with mover_velocity (world frame), in one
                   // azimuth sector: the hard case where a wrong hypothesis has real support
};

struct ScanSpec {
  uint32_t detections = 300;
  int dimensions = 3;  // 2: z = 0 and vz = 0
  Eigen::Vector3d velocity{1.5, -0.4, 0.2};
  double doppler_noise = 0.05;  // standard deviation of the inlier Doppler noise [m/s]
  double outlier_fraction = 0.0;
  OutlierModel outlier_model = OutlierModel::random_doppler;
  double max_outlier_doppler = 10.0;
  Eigen::Vector3d mover_velocity{-6.0, 3.0, 0.0};
  double min_range = 1.0, max_range = 50.0;
  double max_azimuth_deg = 60.0, max_elevation_deg = 20.0;
  bool with_snr = true;  // SNR uniform in [5, 35] dB
  uint64_t seed = 1;
};

struct LabeledScan {
  Scan scan;                     // scan.label holds 1 for inliers, 0 for outliers
  Eigen::Vector3d velocity;      // the truth (vz = 0 in 2-D)
  std::vector<uint8_t> is_inlier;
};

LabeledScan make_scan(const ScanSpec& spec);

}  // namespace rave::synthetic
