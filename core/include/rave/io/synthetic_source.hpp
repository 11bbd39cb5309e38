// rave/io/synthetic_source.hpp - named, seeded synthetic sequences with known inlier labels and
// ground truth, built scan by scan with rave::synthetic::make_scan.
//
// Address a scenario wherever a sequence path is accepted (`rave estimate --scans`, experiment
// files) as
//
//   synthetic:NAME[:KEY=VALUE[,KEY=VALUE...]]
//
// e.g. `synthetic:vehicle_urban_3d` or `synthetic:crowd_mover_3d:seed=7,scans=100`. Keys:
//   seed        base seed (default 1); scan k uses derive_seed(seed, k), so scans are
//               independent of how many are read
//   scans       number of scans (default: the scenario's)
//   detections  detections per scan, fixed (default: the scenario's range, drawn per scan)
//   outliers    outlier fraction in [0, 1) (default: the scenario's)
//
// Scenarios (NAME):
//   handheld_indoor_3d  walking pace, 3-D, wide field of view, short range, 20% random outliers
//   vehicle_urban_3d    5-13 m/s with lateral sway, 3-D, long range, 30% random outliers
//   crowd_mover_3d      slow 3-D platform among one coherent crowd moving together: 30% of
//                       detections on it, 60% (it dominates) in scans 75-99 of every 100
//   automotive_2d       7-17 m/s car, 2-D (z = 0), no SNR, 35% random outliers
// The hard scenarios (synthetic::make_scene_scan; parameters in one table in
// synthetic_source.cpp, the same table in docs/estimators.md "Hard scenarios"): angular noise of
// a few degrees, ghosts, several movers per scan and, in a few percent of the scans, one coherent
// mover holding more than half of the detections; smooth motion with accelerations and stops.
//   hard_handheld_3d    handheld indoors, 0-1.5 m/s with stops, 600 scans
//   hard_vehicle_3d     car up to 15 m/s, narrow elevation field (+-5 deg), 600 scans
//   hard_crowd_3d       slow platform among 2-6 walking people, 450 scans
//   hard_automotive_2d  2-D car radar up to 15 m/s, no SNR, 500 scans
// For these, `outliers=F` replaces the movers by ghosts only (F = 0: static scene only).
// The labels (scan.label: 1 static, 0 moving) are the generator's own, so inlier precision and
// recall are exact. Truth has one row per scan at the scan's stamp.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rave/io/scan_source.hpp"
#include "rave/synthetic.hpp"

namespace rave::io {

struct SyntheticSequence {
  std::string scenario;
  uint64_t seed = 1;
  uint32_t scans = 0;       // 0: the scenario's default
  uint32_t detections = 0;  // 0: the scenario's per-scan range
  double outliers = -1.0;   // < 0: the scenario's
};

const std::vector<std::string>& synthetic_scenario_names();

// True when `path` starts with "synthetic:".
bool is_synthetic_spec(std::string_view path);

// Parses "synthetic:NAME[:k=v,...]"; InputError names the spec, the key and what is allowed.
SyntheticSequence parse_synthetic_spec(std::string_view spec);

// The number of scans of the sequence.
uint32_t synthetic_scan_count(const SyntheticSequence& sequence);
// Scan k of the sequence: the make_scan spec and its stamp. Deterministic in (sequence, k).
synthetic::ScanSpec synthetic_scan_spec(const SyntheticSequence& sequence, uint32_t k,
                                        double& stamp);

// True for the hard scenarios, made by synthetic::make_scene_scan (synthetic_scene_spec);
// the others by synthetic::make_scan (synthetic_scan_spec, which refuses a scene scenario).
bool is_scene_scenario(std::string_view name);
synthetic::SceneSpec synthetic_scene_spec(const SyntheticSequence& sequence, uint32_t k,
                                          double& stamp);

// Scan k of any scenario with its labels and truth, as the source delivers it.
synthetic::LabeledScan synthetic_sequence_scan(const SyntheticSequence& sequence, uint32_t k,
                                               double& stamp);

std::unique_ptr<ScanSource> open_synthetic(std::string_view spec, const SourceOptions& options);

}  // namespace rave::io
