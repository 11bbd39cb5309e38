// tests/core/msac_modes.hpp - the modes of a scan from a small MSAC search, for the mode
// selector's test on the hard scenarios (mode_selection_test.cpp): the selector is tested apart
// from any rejector, with the scenario's noise known.
//
// Its own library (tests/core/CMakeLists.txt), compiled like rave's code and not with the tests'
// compile options: the search is the test's workload (some 140 million residuals over the two
// scenarios), and the sanitized build does not optimise the tests' own code.
#pragma once

#include <cstdint>
#include <vector>

#include "rave/pipeline/mode_selection.hpp"
#include "rave/scan.hpp"

namespace rave::test {

// Up to three modes, each the best MSAC consensus of 150 3-point samples among the detections
// the earlier modes left, with the band 3 s(v), s(v)^2 = sigma_d^2 + |v|^2 sigma_theta^2
// (sigma_theta in radians). Each mode's covariance is s^2 (A^T A)^-1 over its consensus, its
// log-likelihood the truncated MSAC score over the whole scan, so that the modes compare.
std::vector<Mode> msac_modes(const Scan& scan, double sigma_d, double sigma_theta, uint64_t seed);

}  // namespace rave::test
