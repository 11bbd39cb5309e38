// The linear model of ABI 1.1 (RAVE_CAPABILITY_LINEAR_MODEL) end to end: the host's rows
// (rave/plugins/linear_model.hpp), the SDK's n-unknown problem (rave/sdk/doppler.hpp) and every
// in-tree rejector and solver serving it through the client.
//  - A single radar's model (n = dims, a_i = p_i/|p_i|) is the 1.0 Doppler model: each plugin's
//    model answer equals its plain answer to 1e-12 (the same samples and inliers; only the
//    rounding of the n-unknown arithmetic differs).
//  - A planar rig (three 2-D radars at known yaw mountings, unknowns (vx, vy, wz)) and a 3-D rig
//    (four radars, unknowns (v, w)) recover the body's motion from scans with 20% outliers.
#include "rave/plugins/linear_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "rave/loader.hpp"
#include "rave/plugins/client.hpp"
#include "rave/sdk/doppler.hpp"
#include "rave/synthetic.hpp"

namespace {

using rave::LinearModel;
using rave::Mounting;
using rave::Solution;

const std::vector<std::string> kRejectors = {"ransac", "mlesac", "gnc", "none"};
const std::vector<std::string> kSolvers = {"ls", "tls", "bfgs", "ceres", "nlopt"};

// A built plugin library and its one descriptor, kept loaded for the test.
class Plugin {
 public:
  explicit Plugin(const std::string& name)
      : library_(std::string(RAVE_BUILD_PLUGIN_DIR) + "/librave_" + name + ".so") {
    descriptor_ = &library_.entry()()->plugins[0];
  }
  rave::PluginInstance instance() const { return rave::PluginInstance(*descriptor_); }
  const rave_plugin_descriptor& descriptor() const { return *descriptor_; }

 private:
  rave::PluginLibrary library_;
  const rave_plugin_descriptor* descriptor_ = nullptr;
};

rave::synthetic::LabeledScan radar_scan(int dims, const Eigen::Vector3d& velocity, uint64_t seed,
                                        uint32_t detections = 150) {
  rave::synthetic::ScanSpec spec;
  spec.dimensions = dims;
  spec.velocity = velocity;
  spec.detections = detections;
  spec.outlier_fraction = 0.2;
  spec.doppler_noise = 0.03;
  spec.seed = seed;
  return rave::synthetic::make_scan(spec);
}

double max_difference(const Solution& model, const Eigen::Vector3d& velocity) {
  return (model - velocity.head(model.size())).cwiseAbs().maxCoeff();
}

TEST(SdkLinearModel, JacobiEigenvaluesMatchEigen) {
  for (int n = 1; n <= 7; ++n) {
    using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 7, 7>;
    const Eigen::MatrixXd a = Eigen::MatrixXd::Random(n + 3, n);  // more rows than Matrix holds
    const Matrix m = a.transpose() * a;
    Matrix vectors;
    const auto values = rave::sdk::symmetric_eigenvalues(m, &vectors);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> reference{Eigen::MatrixXd(m)};
    const double scale = reference.eigenvalues().cwiseAbs().maxCoeff();
    for (int k = 0; k < n; ++k) {
      EXPECT_NEAR(values(k), reference.eigenvalues()(k), 1e-13 * scale) << "n = " << n;
      // Each column is an eigenvector: M v = lambda v.
      EXPECT_LT((m * vectors.col(k) - values(k) * vectors.col(k)).norm(), 1e-12 * scale);
    }
  }
}

TEST(SdkLinearModel, MinimalSolveAndNormalEquationsSolveTheRows) {
  // Six rows of a 6-unknown model with x = (1..6) and b = -a . x: exact.
  rave::sdk::DopplerProblem p;
  p.unknowns = 6;
  const Solution truth = (Solution(6) << 1, 2, 3, 4, 5, 6).finished();
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(8, 6);
  for (int i = 0; i < 8; ++i) {
    for (int k = 0; k < 6; ++k) p.rows.push_back(a(i, k));
    p.doppler.push_back(-a.row(i).dot(truth));
  }
  const std::array<uint32_t, 6> sample{0, 1, 2, 3, 4, 5};
  const auto minimal = rave::sdk::solve_minimal_model(p, sample, 1e-9);
  ASSERT_TRUE(minimal.has_value());
  EXPECT_LT((*minimal - truth).norm(), 1e-10);
  // Rows 0 and 1 twice: a singular sample is refused.
  const std::array<uint32_t, 6> repeated{0, 1, 0, 1, 2, 3};
  EXPECT_FALSE(rave::sdk::solve_minimal_model(p, repeated, 1e-9).has_value());
  rave::sdk::ModelNormalEquations ne(6);
  for (std::size_t i = 0; i < p.size(); ++i) ne.add(p, i);
  const auto fit = rave::sdk::solve_normal_equations(ne);
  ASSERT_TRUE(fit.has_value());
  EXPECT_LT((*fit - truth).norm(), 1e-10);
  // Exact rows, 8 rows for 6 unknowns: sum e^2 = 0, so the covariance is 0 (finite).
  EXPECT_LT(rave::sdk::least_squares_covariance(ne, 0.0).cwiseAbs().maxCoeff(), 1e-300);
}

TEST(LinearModel, SingleRadarModelAnswersAsThePlainCall) {
  for (const std::string& name : kRejectors) {
    const Plugin plugin(name);
    EXPECT_TRUE(plugin.descriptor().capabilities & RAVE_CAPABILITY_LINEAR_MODEL) << name;
    rave::PluginInstance instance = plugin.instance();
    for (int dims : {2, 3}) {
      const auto labeled = radar_scan(dims, {1.5, -0.4, dims == 3 ? 0.2 : 0.0}, 11 + dims);
      const LinearModel model = rave::doppler_model(labeled.scan, dims);
      const rave::LinearModelView view = model.view();
      rave::RejectRequest request;
      request.scan = &labeled.scan;
      request.dimensions = dims;
      request.seed = 5;
      const rave::RejectResult plain = instance.reject(request);
      request.model = &view;
      const rave::RejectResult modelled = instance.reject(request);
      ASSERT_TRUE(plain.ok() && modelled.ok()) << name << ": " << plain.error << modelled.error;
      EXPECT_EQ(plain.mask, modelled.mask) << name << " " << dims << "-D";
      ASSERT_EQ(modelled.solution.size(), dims);
      EXPECT_LT(max_difference(modelled.solution, plain.velocity), 1e-12) << name << " " << dims;
    }
  }
  for (const std::string& name : kSolvers) {
    const Plugin plugin(name);
    EXPECT_TRUE(plugin.descriptor().capabilities & RAVE_CAPABILITY_LINEAR_MODEL) << name;
    rave::PluginInstance instance = plugin.instance();
    for (int dims : {2, 3}) {
      const auto labeled = radar_scan(dims, {1.5, -0.4, dims == 3 ? 0.2 : 0.0}, 21 + dims);
      const LinearModel model = rave::doppler_model(labeled.scan, dims);
      const rave::LinearModelView view = model.view();
      rave::SolveRequest request;
      request.scan = &labeled.scan;
      request.dimensions = dims;
      request.inlier_mask = labeled.is_inlier;
      request.initial_velocity = Eigen::Vector3d(1.0, 0.0, 0.0);
      const rave::SolveResult plain = instance.solve(request);
      request.model = &view;
      request.initial_solution = Solution(request.initial_velocity.head(dims));
      const rave::SolveResult modelled = instance.solve(request);
      ASSERT_TRUE(plain.ok() && modelled.ok()) << name << ": " << plain.error << modelled.error;
      ASSERT_EQ(modelled.solution.size(), dims);
      EXPECT_LT(max_difference(modelled.solution, plain.velocity), 1e-12) << name << " " << dims;
      const Eigen::MatrixXd block = plain.covariance.topLeftCorner(dims, dims);
      EXPECT_LT((modelled.solution_covariance - block).cwiseAbs().maxCoeff(),
                1e-9 * block.cwiseAbs().maxCoeff())
          << name << " " << dims << "-D covariance";
    }
  }
}

// A rig's scans from the body motion: each radar sees the velocity of its own frame.
struct RigScene {
  rave::Scan scan;
  LinearModel model;
  std::vector<uint8_t> is_inlier;
};

RigScene rig_scene(const std::vector<Mounting>& mountings, const Solution& motion, int dims,
                   uint64_t seed) {
  RigScene scene;
  scene.model.unknowns = static_cast<int>(motion.size());
  for (std::size_t k = 0; k < mountings.size(); ++k) {
    const auto labeled = radar_scan(dims, rave::radar_velocity(mountings[k], motion), seed + k);
    rave::append_rig_rows(scene.model, labeled.scan, mountings[k]);
    for (auto [to, from] : {std::pair{&scene.scan.x, &labeled.scan.x},
                            {&scene.scan.y, &labeled.scan.y},
                            {&scene.scan.z, &labeled.scan.z},
                            {&scene.scan.doppler, &labeled.scan.doppler},
                            {&scene.scan.snr, &labeled.scan.snr}}) {
      to->insert(to->end(), from->begin(), from->end());
    }
    scene.is_inlier.insert(scene.is_inlier.end(), labeled.is_inlier.begin(),
                           labeled.is_inlier.end());
  }
  return scene;
}

// Every rejector, then ls on its inliers, and every solver on the true inliers, recover the
// motion within `tolerance` (per unknown: m/s and rad/s).
void expect_recovered(const RigScene& scene, const Solution& motion, int dims, double tolerance) {
  const rave::LinearModelView view = scene.model.view();
  const Plugin ls("ls");
  rave::PluginInstance refit = ls.instance();
  for (const std::string& name : kRejectors) {
    const Plugin plugin(name);  // loaded while its instance lives
    rave::PluginInstance rejector = plugin.instance();
    rave::RejectRequest request;
    request.scan = &scene.scan;
    request.dimensions = dims;
    request.seed = 3;
    request.model = &view;
    const rave::RejectResult rejected = rejector.reject(request);
    ASSERT_TRUE(rejected.ok()) << name << ": " << rejected.error;
    if (rejected.stats.termination == RAVE_TERMINATION_ALL_INLIERS) continue;  // none: no rejection
    EXPECT_LT((rejected.solution - motion).cwiseAbs().maxCoeff(), tolerance) << name;
    rave::SolveRequest solve;
    solve.scan = &scene.scan;
    solve.dimensions = dims;
    solve.inlier_mask = rejected.mask;
    solve.model = &view;
    const rave::SolveResult refined = refit.solve(solve);
    ASSERT_TRUE(refined.ok()) << name << " + ls: " << refined.error;
    EXPECT_LT((refined.solution - motion).cwiseAbs().maxCoeff(), tolerance) << name << " + ls";
  }
  for (const std::string& name : kSolvers) {
    const Plugin plugin(name);
    rave::PluginInstance solver = plugin.instance();
    rave::SolveRequest request;
    request.scan = &scene.scan;
    request.dimensions = dims;
    request.inlier_mask = scene.is_inlier;
    request.model = &view;
    request.initial_solution = Solution::Zero(motion.size());
    const rave::SolveResult solved = solver.solve(request);
    ASSERT_TRUE(solved.ok()) << name << ": " << solved.error;
    EXPECT_LT((solved.solution - motion).cwiseAbs().maxCoeff(), tolerance) << name;
    const Eigen::MatrixXd covariance = solved.solution_covariance;
    EXPECT_TRUE(covariance.allFinite()) << name;
  }
}

TEST(LinearModel, PlanarRigRecoversBodyMotionDespiteOutliers) {
  // A car: a front radar, two rear corner radars looking sideways (x forward, y left).
  const std::vector<Mounting> mountings = {Mounting::planar(3.6, 0.0, 0.0),
                                           Mounting::planar(-0.8, 0.9, 1.9),
                                           Mounting::planar(-0.8, -0.9, -1.9)};
  const Solution motion = (Solution(3) << 8.0, 0.3, 0.25).finished();  // vx, vy [m/s], wz [rad/s]
  const RigScene scene = rig_scene(mountings, motion, 2, 40);
  // Truth: every static row has residual 0 up to the Doppler noise.
  for (std::size_t i = 0; i < scene.model.size(); ++i) {
    if (!scene.is_inlier[i]) continue;
    double e = scene.model.measurements[i];
    for (int k = 0; k < 3; ++k) e += scene.model.rows[3 * i + k] * motion(k);
    ASSERT_LT(std::abs(e), 0.2) << "row " << i << ": the sign convention of the rows is wrong";
  }
  expect_recovered(scene, motion, 2, 0.03);
}

TEST(LinearModel, FullRigRecoversVelocityAndAngularVelocity) {
  // Four 3-D radars spread over the body, turned and pitched, so that w is observable.
  std::vector<Mounting> mountings = {
      Mounting::planar(3.6, 0.0, 0.0, 0.5), Mounting::planar(-0.8, 0.9, 1.6, 0.8),
      Mounting::planar(-0.8, -0.9, -1.6, 0.8), Mounting::planar(1.0, 0.0, 3.1, 1.8)};
  mountings[3].rotation =
      mountings[3].rotation * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Solution motion = (Solution(6) << 5.0, 0.5, 0.1, 0.05, -0.04, 0.2).finished();
  const RigScene scene = rig_scene(mountings, motion, 3, 60);
  expect_recovered(scene, motion, 3, 0.06);
}

}  // namespace
