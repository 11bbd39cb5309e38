// validate_rejector_output / validate_solver_output: the one rule for an ok answer (see
// rave/plugins/validate.hpp), each clause refused alone, and what today's plugins give accepted.
#include "rave/plugins/validate.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace {

using ::testing::HasSubstr;

rave::RejectResult good_rejection() {
  rave::RejectResult r;
  r.status = RAVE_STATUS_OK;
  r.velocity = Eigen::Vector3d(1.0, -0.5, 0.2);
  r.mask = {1, 0, 1, 1};
  r.stats.inliers = 3;
  return r;
}

rave::SolveResult good_solution(int dims) {
  rave::SolveResult s;
  s.status = RAVE_STATUS_OK;
  s.velocity = Eigen::Vector3d(1.0, -0.5, dims == 3 ? 0.2 : 0.0);
  s.covariance << 4e-4, 1e-5, 2e-5, 1e-5, 3e-4, 0.0, 2e-5, 0.0, 9e-4;
  if (dims == 2) {
    s.covariance.row(2).setConstant(NAN);
    s.covariance.col(2).setConstant(NAN);
  }
  return s;
}

TEST(ValidateRejector, AcceptsAConsistentAnswer) {
  EXPECT_EQ(rave::validate_rejector_output(good_rejection(), 3), "");
  rave::RejectResult two_d = good_rejection();
  two_d.velocity.z() = 0.0;
  EXPECT_EQ(rave::validate_rejector_output(two_d, 2), "");
}

TEST(ValidateRejector, RefusesEachBrokenClause) {
  rave::RejectResult r = good_rejection();
  r.velocity.y() = NAN;
  EXPECT_THAT(rave::validate_rejector_output(r, 3), HasSubstr("NaN or infinite velocity"));
  r = good_rejection();
  EXPECT_THAT(rave::validate_rejector_output(r, 2), HasSubstr("vz = 0.2"));  // vz must be 0 in 2-D
  r = good_rejection();
  r.mask[1] = rave::kUnwrittenFlag;
  EXPECT_THAT(rave::validate_rejector_output(r, 3), HasSubstr("mask flag 1 at 171"));
  r = good_rejection();
  r.wrote_past_mask = true;
  EXPECT_THAT(rave::validate_rejector_output(r, 3), HasSubstr("past the mask's capacity"));
  r = good_rejection();
  r.stats.inliers = 4;
  EXPECT_THAT(rave::validate_rejector_output(r, 3),
              HasSubstr("reported 4 inliers but its mask holds 3"));
}

TEST(ValidateSolver, AcceptsFiniteSymmetricSemiDefiniteAndUnknownCovariances) {
  EXPECT_EQ(rave::validate_solver_output(good_solution(3), 3), "");
  EXPECT_EQ(rave::validate_solver_output(good_solution(2), 2), "");
  // Singular but positive semi-definite (one direction without information).
  rave::SolveResult s = good_solution(3);
  s.covariance = Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal();
  EXPECT_EQ(rave::validate_solver_output(s, 3), "");
  // All NaN: unknown, e.g. as many inliers as unknowns (ls with 2 inliers in 2-D does this).
  s.covariance.setConstant(NAN);
  EXPECT_EQ(rave::validate_solver_output(s, 3), "");
  rave::SolveResult flat = good_solution(2);
  flat.covariance.setConstant(NAN);
  EXPECT_EQ(rave::validate_solver_output(flat, 2), "");
}

TEST(ValidateSolver, RefusesEachBrokenClause) {
  rave::SolveResult s = good_solution(3);
  s.velocity.x() = INFINITY;
  EXPECT_THAT(rave::validate_solver_output(s, 3), HasSubstr("NaN or infinite velocity"));
  s = good_solution(3);
  s.covariance(1, 1) = NAN;
  EXPECT_THAT(rave::validate_solver_output(s, 3), HasSubstr("beside finite ones"));
  s = good_solution(3);
  s.covariance(0, 0) = INFINITY;
  EXPECT_THAT(rave::validate_solver_output(s, 3), HasSubstr("NaN or infinite entries"));
  s = good_solution(3);
  s.covariance(0, 1) = 2e-5;  // (1, 0) stays 1e-5
  EXPECT_THAT(rave::validate_solver_output(s, 3), HasSubstr("not symmetric"));
  s = good_solution(3);
  s.covariance(2, 2) = -1e-4;
  EXPECT_THAT(rave::validate_solver_output(s, 3), HasSubstr("not positive semi-definite"));
  s = good_solution(2);
  s.covariance(2, 2) = 1.0;
  EXPECT_THAT(rave::validate_solver_output(s, 2), HasSubstr("z row or column is not NaN"));
  s = good_solution(2);
  s.velocity.z() = 0.1;
  EXPECT_THAT(rave::validate_solver_output(s, 2), HasSubstr("vz = 0.1"));
}

// The tolerance: rounding in a plugin's symmetric product is accepted, a real asymmetry is not.
TEST(ValidateSolver, SymmetryAndDefinitenessAreCheckedToOnePartIn1e9) {
  rave::SolveResult s = good_solution(3);
  s.covariance(0, 1) += 1e-9 * 9e-4 * 0.5;
  EXPECT_EQ(rave::validate_solver_output(s, 3), "");
  s.covariance(0, 1) += 1e-9 * 9e-4 * 2.0;
  EXPECT_THAT(rave::validate_solver_output(s, 3), HasSubstr("not symmetric"));
}

// ABI 1.1: a linear model's answers and several hypotheses.
rave::Hypothesis hypothesis_of(const rave::RejectResult& r) {
  rave::Hypothesis h;
  h.inliers = r.stats.inliers;
  h.solution = r.solution.size() > 0 ? r.solution : rave::Solution(Eigen::Vector3d(r.velocity));
  h.covariance = rave::SolutionCovariance::Constant(h.solution.size(), h.solution.size(), NAN);
  h.mask = rave::BorrowedArray<uint8_t>(r.mask);
  return h;
}

TEST(ValidateRejector, ModelAnswersAndHypotheses) {
  rave::RejectResult r = good_rejection();
  r.velocity = Eigen::Vector3d::Constant(NAN);  // unspecified with a model
  r.solution = (rave::Solution(3) << 8.0, 0.2, 0.25).finished();
  r.hypotheses = {hypothesis_of(r)};
  EXPECT_EQ(rave::validate_rejector_output(r, 2), "");
  rave::Hypothesis second = hypothesis_of(r);
  second.solution(0) = -3.0;
  second.inliers = 1;
  const std::vector<uint8_t> second_mask = {0, 1, 0, 0};
  second.mask = rave::BorrowedArray<uint8_t>(second_mask);
  r.hypotheses.push_back(second);
  EXPECT_EQ(rave::validate_rejector_output(r, 2), "");

  rave::RejectResult broken = r;
  broken.solution(1) = INFINITY;
  EXPECT_THAT(rave::validate_rejector_output(broken, 2), HasSubstr("infinite model solution"));
  broken = r;
  broken.hypotheses[1].inliers = 2;  // its mask holds 1
  EXPECT_THAT(rave::validate_rejector_output(broken, 2),
              HasSubstr("hypothesis 1: 2 inliers but its mask holds 1"));
  broken = r;
  broken.hypotheses[0].solution(2) = 0.3;
  EXPECT_THAT(rave::validate_rejector_output(broken, 2), HasSubstr("hypothesis 0"));
  broken = r;
  broken.hypotheses[1].covariance.setIdentity();
  broken.hypotheses[1].covariance(0, 1) = 0.5;  // not symmetric
  EXPECT_THAT(rave::validate_rejector_output(broken, 2),
              HasSubstr("hypothesis 1: a covariance that is not symmetric"));
  broken = r;
  broken.hypotheses[1].inliers = 9;
  broken.hypotheses[1].mask = {};
  EXPECT_THAT(rave::validate_rejector_output(broken, 2), HasSubstr("9 inliers of 4 detections"));
  broken = r;
  broken.wrote_too_many_hypotheses = true;
  EXPECT_THAT(rave::validate_rejector_output(broken, 2), HasSubstr("more hypotheses"));
}

TEST(ValidateRejector, VelocityHypothesesFollowTheVelocityRule) {
  rave::RejectResult r = good_rejection();
  r.hypotheses = {hypothesis_of(r)};
  EXPECT_EQ(rave::validate_rejector_output(r, 3), "");
  r.hypotheses[0].solution(0) += 1e-9;  // not the 1.0 velocity
  EXPECT_THAT(rave::validate_rejector_output(r, 3), HasSubstr("hypothesis 0"));
}

TEST(ValidateSolver, ModelSolutionAndCovariance) {
  rave::SolveResult s = good_solution(3);
  s.velocity = Eigen::Vector3d::Constant(NAN);
  s.solution = (rave::Solution(6) << 5, 0.5, 0.1, 0.05, -0.04, 0.2).finished();
  s.solution_covariance = rave::SolutionCovariance::Identity(6, 6) * 1e-4;
  EXPECT_EQ(rave::validate_solver_output(s, 3), "");
  s.solution_covariance.setConstant(NAN);
  EXPECT_EQ(rave::validate_solver_output(s, 3), "");  // unknown
  s.solution_covariance = rave::SolutionCovariance::Identity(6, 6);
  s.solution_covariance(5, 5) = -1.0;
  EXPECT_THAT(rave::validate_solver_output(s, 3), HasSubstr("not positive semi-definite"));
  s.solution_covariance(5, 5) = NAN;
  EXPECT_THAT(rave::validate_solver_output(s, 3), HasSubstr("NaN or infinite entries"));
  s.solution_covariance = rave::SolutionCovariance::Identity(6, 6);
  s.solution(3) = NAN;
  EXPECT_THAT(rave::validate_solver_output(s, 3), HasSubstr("NaN or infinite model solution"));
}

}  // namespace
