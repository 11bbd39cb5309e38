// rave/plugins/validate.hpp - what the host accepts from a plugin that answered RAVE_STATUS_OK.
//
// The one rule, used by the pipeline (a violation makes the scan `failed`, naming the plugin) and
// by the conformance suite (a violation fails the check). It is the rule documented in plugin.h
// ("What the host checks of an answer") and docs/abi.md:
//  - velocity: the observable components finite; vz exactly 0 in 2-D;
//  - rejector: every mask flag 0 or 1, nothing written past mask_capacity, stats.inliers equal
//    to the number of 1 flags;
//  - solver covariance: the observable block (3x3, or the top-left 2x2 in 2-D) either entirely
//    NaN (unknown: no redundancy to estimate the noise from, e.g. as many inliers as unknowns) or
//    finite, symmetric and positive semi-definite, both to 1e-9 of its largest entry; in 2-D
//    every entry involving z NaN;
//  - ABI 1.1, with a linear model: the model's solution finite instead of the velocity (whose
//    fields are then unspecified), and the solver's n x n solution_covariance as above (all NaN,
//    or finite, symmetric, positive semi-definite);
//  - ABI 1.1 hypotheses: no more than their capacity; each with a finite solution (as the
//    velocity or the model's), inliers <= count, a covariance as a solver's or all NaN, and its
//    mask (when asked for) of 0/1 flags holding its inlier count; hypothesis 0 equal to the
//    answer's own fields (solution, inlier count, mask).
// Each returns "" when the output is acceptable, else what is wrong (the caller names the plugin).
#pragma once

#include <string>

#include "rave/plugins/client.hpp"

namespace rave {

std::string validate_rejector_output(const RejectResult& result, int dimensions);
std::string validate_solver_output(const SolveResult& result, int dimensions);

// "(vx, vy, vz)" as these messages print a velocity.
std::string vector_text(const Eigen::Vector3d& v);

}  // namespace rave
