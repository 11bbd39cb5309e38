// The scans the conformance checks give a plugin: synthetic ones with truth, and the edge cases
// (empty, NaN, too few detections, degenerate geometry).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "rave/plugins/linear_model.hpp"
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

// ABI 1.1: a problem with a linear model, and its truth (the model's n unknowns).
struct ModelProblem {
  Problem problem;  // the detections (and the true inlier mask for a solver)
  LinearModel model;
  Solution truth;
};

// One radar's scan as its own Doppler model (n = dims, a_i = p_i / |p_i|), so that a plugin's
// answer to it must equal its plain answer to `p`.
ModelProblem single_radar_model(const Problem& p);

// A rig of radars on one body, 150 detections each, `outlier_fraction` of them outliers:
// unknowns 3 = three 2-D radars at planar mountings, body motion (vx, vy, wz); 6 = four 3-D
// radars, turned and pitched, body motion (v, w).
ModelProblem rig_problem(int unknowns, double outlier_fraction, uint64_t seed);

// A 2-D scan whose outliers are one coherent mover (the other motion of the scene), 40% of 300
// detections: a rejector with RAVE_CAPABILITY_HYPOTHESES must find both modes.
Problem two_motion_problem(uint64_t seed);

}  // namespace rave::conformance
