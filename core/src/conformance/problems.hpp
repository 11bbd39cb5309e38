// The scans the conformance checks give a plugin: synthetic ones with truth, and the edge cases
// (empty, NaN, too few detections, degenerate geometry).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "rave/scan.hpp"

namespace rave::conformance {

struct Problem {
  Scan scan;
  int dimensions = 3;
  uint64_t seed = 1;
  std::vector<uint8_t> solver_mask;  // what a solver is given; empty = every detection
  Eigen::Vector3d truth = Eigen::Vector3d::Constant(NAN);
  std::string name;  // for messages
};

// A synthetic scan (rave/synthetic.hpp); `true_mask`: a solver gets the true inlier labels.
Problem synthetic_problem(int dims, double outlier_fraction, uint64_t seed, bool true_mask,
                          uint32_t detections = 200);

std::vector<Problem> empty_scans();
std::vector<Problem> nan_scans();
std::vector<Problem> too_few_scans();
// 2-D: every detection on one line of sight (rank 1). 3-D: every detection in the z = 0 plane,
// so vz is unobservable (rank 2).
std::vector<Problem> degenerate_scans();

}  // namespace rave::conformance
