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
  Scan scan;                 // scan.label holds 1 for inliers, 0 for outliers
  Eigen::Vector3d velocity;  // the truth (vz = 0 in 2-D)
  std::vector<uint8_t> is_inlier;
};

LabeledScan make_scan(const ScanSpec& spec);

// --- Scenes: the hard cases (make_scene_scan) ---------------------------------------------------
//
// A scene scan draws the effects that break a per-scan consensus estimator, which make_scan does
// not: the detection's reported direction is off its true one (errors in the variables, so a
// static detection's Doppler residual grows like |v| times the angular error), ghosts whose
// Doppler is unrelated to geometry, several objects moving with velocities of their own (one of
// them may hold most of the detections), and SNR that is lower on average for the outliers.

// One object moving with its own velocity: its detections lie in an azimuth sector.
struct Mover {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // over ground, in the radar's axes
  double share = 0.1;                                  // fraction of the scan's detections on it
  double azimuth_deg = 0.0;                            // centre of its sector
  double width_deg = 10.0;                             // sector width
};

enum class Origin : int8_t { ghost = -1, static_scene = 0 };  // mover k is Origin(k + 1)

struct SceneSpec {
  uint32_t detections = 200;
  int dimensions = 3;                                  // 2: z = 0 and vz = 0, no elevation noise
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // the radar's, in its own axes
  double doppler_noise = 0.05;       // standard deviation of every detection's Doppler [m/s]
  double azimuth_noise_deg = 0.0;    // standard deviation of the reported azimuth's error
  double elevation_noise_deg = 0.0;  // same for elevation (3-D only)
  double ghost_fraction = 0.0;       // detections with a Doppler unrelated to geometry
  double max_ghost_doppler = 5.0;    // ghost Doppler uniform in [-max, max]
  std::vector<Mover> movers;         // sum of shares + ghost_fraction < 1; the rest is static
  double min_range = 1.0, max_range = 50.0;
  double max_azimuth_deg = 60.0, max_elevation_deg = 20.0;
  bool with_snr = true;
  // SNR [dB]: normal, clipped to [0, 60]; movers and ghosts are weaker on average (a person or a
  // multipath reflection returns less than a wall).
  double static_snr_db = 20.0, mover_snr_db = 15.0, ghost_snr_db = 11.0, snr_spread_db = 5.0;
  uint64_t seed = 1;
};

struct SceneScan {
  LabeledScan labeled;                  // label 1 = static scene, 0 = mover or ghost
  std::vector<Origin> origin;           // per detection
  std::vector<double> azimuth_error;    // reported - true azimuth [rad], per detection
  std::vector<double> elevation_error;  // reported - true elevation [rad] (0 in 2-D)
};

SceneScan make_scene_scan(const SceneSpec& spec);

}  // namespace rave::synthetic
