#include "rave/motion/detection_fusion.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <string>

#include "rave/motion/kinematics.hpp"
#include "rave/sdk/random.hpp"

namespace rave::motion {
namespace {

// In-process linear-model plugins through the real ABI (rave/plugin.h), so that this test does
// not depend on which plugin libraries of the build serve models yet: a RANSAC over the rows
// (threshold 0.15 m/s) and a least-squares solver with the residual-variance covariance.
using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

struct Rows {
  Matrix a;
  Vector b;
};

Rows rows_of(const rave_linear_model& m) {
  Rows r{Matrix(m.count, m.unknowns), Vector(m.count)};
  for (uint32_t i = 0; i < m.count; ++i) {
    r.b(i) = m.measurements[i];
    for (uint32_t k = 0; k < m.unknowns; ++k) r.a(i, k) = m.rows[i * m.unknowns + k];
  }
  return r;
}

Vector least_squares(const Rows& r, const uint8_t* mask) {
  Matrix a = r.a;
  Vector b = r.b;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    if (mask != nullptr && mask[i] == 0) a.row(i).setZero(), b(i) = 0.0;
  }
  return (a.transpose() * a).ldlt().solve(-a.transpose() * b);
}

const char* no_error(const rave_plugin_instance*) { return ""; }
void destroy(rave_plugin_instance* instance) { delete instance; }

rave_status ransac(rave_plugin_instance*, const rave_rejector_input* in, rave_rejector_output* out,
                   rave_rejector_stats* stats) {
  if (in->model == nullptr) return RAVE_STATUS_INVALID_ARGUMENT;
  const Rows r = rows_of(*in->model);
  const auto n = static_cast<uint32_t>(r.a.cols()), count = static_cast<uint32_t>(r.a.rows());
  sdk::SplitMix64 rng(in->seed);
  std::vector<uint8_t> best(count, 0), mask(count);
  uint32_t best_support = 0;
  for (int it = 0; it < 300; ++it) {
    std::vector<uint32_t> sample(n);
    sdk::sample_distinct(rng, count, n, sample.data());
    Matrix a(n, n);
    Vector b(n);
    for (uint32_t k = 0; k < n; ++k) a.row(k) = r.a.row(sample[k]), b(k) = r.b(sample[k]);
    const Vector x = a.fullPivLu().solve(-b);
    if (!x.allFinite()) continue;
    const Vector residual = r.b + r.a * x;
    uint32_t support = 0;
    for (uint32_t i = 0; i < count; ++i) support += mask[i] = std::abs(residual(i)) < 0.15;
    if (support > best_support) best_support = support, best = mask;
  }
  std::memcpy(out->inlier_mask, best.data(), count);
  const Vector x = least_squares(r, best.data());
  for (uint32_t k = 0; k < n; ++k) out->solution[k] = x(k);
  stats->inliers = best_support;
  stats->iterations = 300;
  stats->termination = RAVE_TERMINATION_MAX_ITERATIONS;
  return RAVE_STATUS_OK;
}

rave_status solve(rave_plugin_instance*, const rave_solver_input* in, rave_solver_output* out,
                  rave_solver_stats* stats) {
  if (in->model == nullptr) return RAVE_STATUS_INVALID_ARGUMENT;
  const Rows r = rows_of(*in->model);
  const Vector x = least_squares(r, in->inlier_mask);
  double sum = 0.0;
  Matrix normal = Matrix::Zero(r.a.cols(), r.a.cols());
  Eigen::Index used = 0;
  for (Eigen::Index i = 0; i < r.a.rows(); ++i) {
    if (in->inlier_mask != nullptr && in->inlier_mask[i] == 0) continue;
    const double e = r.b(i) + r.a.row(i).dot(x);
    sum += e * e;
    normal += r.a.row(i).transpose() * r.a.row(i);
    ++used;
  }
  const Matrix covariance = sum / double(used - r.a.cols()) * normal.inverse();
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    out->solution[k] = x(k);
    for (Eigen::Index j = 0; j < x.size(); ++j)
      out->solution_covariance[k * x.size() + j] = covariance(k, j);
  }
  stats->termination = RAVE_TERMINATION_CLOSED_FORM;
  return RAVE_STATUS_OK;
}

template <rave_plugin_kind Kind>
rave_status create(const rave_config*, rave_plugin_instance** out, rave_create_error*) {
  auto* instance = new rave_plugin_instance{};
  instance->struct_size = sizeof(rave_plugin_instance);
  instance->last_error = no_error;
  instance->destroy = destroy;
  if (Kind == RAVE_PLUGIN_KIND_OUTLIER_REJECTOR) instance->reject = ransac;
  if (Kind == RAVE_PLUGIN_KIND_SOLVER) instance->solve = solve;
  *out = instance;
  return RAVE_STATUS_OK;
}

rave_plugin_descriptor descriptor(rave_plugin_kind kind, const char* id, rave_capabilities caps) {
  rave_plugin_descriptor d{};
  d.struct_size = sizeof(rave_plugin_descriptor);
  d.kind = kind;
  d.id = id;
  d.version = "1.0.0";
  d.description = "test";
  d.create = kind == RAVE_PLUGIN_KIND_SOLVER ? create<RAVE_PLUGIN_KIND_SOLVER>
                                             : create<RAVE_PLUGIN_KIND_OUTLIER_REJECTOR>;
  d.capabilities = caps;
  return d;
}

const rave_plugin_descriptor kRansac =
    descriptor(RAVE_PLUGIN_KIND_OUTLIER_REJECTOR, "test_ransac", RAVE_CAPABILITY_LINEAR_MODEL);
const rave_plugin_descriptor kLs =
    descriptor(RAVE_PLUGIN_KIND_SOLVER, "test_ls", RAVE_CAPABILITY_LINEAR_MODEL);
const rave_plugin_descriptor kOldLs = descriptor(RAVE_PLUGIN_KIND_SOLVER, "old_ls", 0);

Rig nuscenes_like_rig() {
  return parse_rig(R"(
[[radar]]
name = "front"
folder = "f"
x = 3.412
y = 0
z = 0.5
yaw = 0.0035
[[radar]]
name = "left"
folder = "l"
x = 2.422
y = 0.8
z = 0.78
yaw = 1.542
[[radar]]
name = "rear_right"
folder = "rr"
x = -0.562
y = -0.618
z = 0.53
yaw = -3.074
)",
                   "rig.toml");
}

// Body motion at time t: accelerating through a turn.
Solution motion_at(double t) {
  Solution x(3);
  x << 8.0 + 0.5 * t, 0.0, 0.1 + 0.05 * t;
  return x;
}

// Radar r's scan at `stamp`: `count` static detections with 0.03 m/s noise, and a share
// `movers` of detections on objects moving with their own velocity.
Scan scan_of(const RadarMount& mount, double stamp, int count, double movers,
             sdk::SplitMix64& rng) {
  const Solution x = motion_at(stamp);
  Scan scan;
  scan.stamp = stamp;
  for (int i = 0; i < count; ++i) {
    const double azimuth = rng.uniform(-1.3, 1.3), range = rng.uniform(3.0, 60.0);
    const Eigen::Vector2d u(std::cos(azimuth), std::sin(azimuth));
    double doppler = planar_doppler_row(mount, u).dot(x) + 0.03 * rng.normal();
    if (rng.uniform() < movers) doppler += rng.uniform(2.0, 8.0);
    scan.x.push_back(range * u.x());
    scan.y.push_back(range * u.y());
    scan.z.push_back(0.0);
    scan.doppler.push_back(doppler);
  }
  return scan;
}

// Three radars at 13 Hz, 25 ms apart, for `seconds`; the left radar sees mostly movers in
// every other scan (the nuScenes side-radar failures).
std::vector<std::vector<Scan>> rig_scans(const Rig& rig, double seconds) {
  sdk::SplitMix64 rng(3);
  std::vector<std::vector<Scan>> scans(rig.radars.size());
  for (std::size_t r = 0; r < rig.radars.size(); ++r) {
    for (int k = 0; 0.077 * k + 0.025 * double(r) < seconds; ++k) {
      const double movers = r == 1 && k % 2 == 0 ? 0.7 : 0.1;
      scans[r].push_back(scan_of(rig.radars[r], 0.077 * k + 0.025 * double(r), 60, movers, rng));
    }
  }
  return scans;
}

PipelineOptions pipeline_options() {
  PipelineOptions options;
  options.zero_velocity.enabled = true;
  return options;
}

TEST(DetectionFusion, RecoversTheBodyMotionThroughTheRejectorAndSolver) {
  const Rig rig = nuscenes_like_rig();
  const auto scans = rig_scans(rig, 3.0);
  const std::vector<RigScan> gated = gate_rig_scans(pipeline_options(), scans);
  DetectionFusion fusion(PluginInstance(kRansac), PluginInstance(kLs), pipeline_options(), rig,
                         BodyAxes::planar);
  const std::vector<BodyEstimate> body = fuse_detections(fusion, gated);
  std::size_t steps = 0;
  for (std::size_t k = 0; k < gated.size(); ++k)
    steps += k == 0 || gated[k].scan.stamp != gated[k - 1].scan.stamp;
  ASSERT_EQ(body.size(), steps);
  double worst_speed = 0.0, worst_yaw = 0.0;
  for (const BodyEstimate& e : body) {
    if (e.stamp < 0.3) continue;  // the first steps see fewer radars
    ASSERT_TRUE(e.usable()) << e.stamp;
    const Solution truth = motion_at(e.stamp);
    worst_speed = std::max(worst_speed, std::abs(e.motion.linear.x() - truth(0)));
    worst_yaw = std::max(worst_yaw, std::abs(e.motion.angular.z() - truth(2)));
  }
  // 60 detections a radar with 0.03 m/s noise: a few cm/s and a few mrad/s at most, the
  // time misalignment within +-40 ms (0.5 m/s^2, 0.05 rad/s^2) adding at most 2 cm/s, 2 mrad/s.
  EXPECT_LT(worst_speed, 0.05);
  EXPECT_LT(worst_yaw, 0.01);
}

TEST(DetectionFusion, OneStepReportsItsProblem) {
  const Rig rig = nuscenes_like_rig();
  const auto scans = rig_scans(rig, 0.2);
  const std::vector<RigScan> gated = gate_rig_scans(pipeline_options(), scans);
  DetectionFusion fusion(PluginInstance(kRansac), PluginInstance(kLs), pipeline_options(), rig,
                         BodyAxes::planar);
  std::vector<const RigScan*> window;
  for (const RigScan& s : gated) window.push_back(&s);  // every radar, 0..0.2 s
  const FusedStep& step = fusion.step(0.1, window, 0);
  ASSERT_TRUE(step.solved) << step.failure;
  EXPECT_TRUE(step.accepted);
  EXPECT_EQ(step.radars, 3u);
  EXPECT_EQ(step.scans, gated.size());
  EXPECT_EQ(step.rows, 60u * gated.size());
  EXPECT_GT(step.inliers, step.rows / 2);
  EXPECT_NEAR(step.solution(0), motion_at(0.1)(0), 0.1);
}

TEST(DetectionFusion, OneRadarAloneCannotSeeTheYawRate) {
  // A front radar's rows have wz = 3.4 vy: the problem is degenerate, the step not solved.
  const Rig rig = nuscenes_like_rig();
  sdk::SplitMix64 rng(5);
  RigScan front{0, scan_of(rig.radars[0], 0.0, 60, 0.0, rng)};
  const RigScan* window[] = {&front};
  DetectionFusion fusion(PluginInstance(kRansac), PluginInstance(kLs), pipeline_options(), rig,
                         BodyAxes::planar);
  const FusedStep& step = fusion.step(0.0, window, 0);
  EXPECT_FALSE(step.solved);
  EXPECT_NE(step.failure.find("degenerate"), std::string::npos) << step.failure;
}

TEST(DetectionFusion, StandstillGivesZeroMotion) {
  const Rig rig = nuscenes_like_rig();
  RigScan still{0, {}};
  for (int i = 0; i < 30; ++i) {
    still.scan.x.push_back(10.0);
    still.scan.y.push_back(i - 15.0);
    still.scan.z.push_back(0.0);
    still.scan.doppler.push_back(0.0);
  }
  const RigScan* window[] = {&still};
  DetectionFusion fusion(PluginInstance(kRansac), PluginInstance(kLs), pipeline_options(), rig,
                         BodyAxes::planar);
  const FusedStep& step = fusion.step(0.0, window, 0);
  EXPECT_TRUE(step.standstill);
  EXPECT_TRUE(step.accepted);
  EXPECT_EQ(step.solution.norm(), 0.0);
}

TEST(DetectionFusion, RefusesAPluginWithoutLinearModels) {
  const Rig rig = nuscenes_like_rig();
  try {
    DetectionFusion fusion(PluginInstance(kRansac), PluginInstance(kOldLs), pipeline_options(), rig,
                           BodyAxes::planar);
    FAIL() << "accepted a 1.0 solver";
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("old_ls"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("LINEAR_MODEL"), std::string::npos) << e.what();
  }
}

TEST(DetectionFusion, RefusesBadOptions) {
  DetectionFusionOptions options;
  options.window = -0.01;
  EXPECT_THROW(validate(options), std::invalid_argument);
}

}  // namespace
}  // namespace rave::motion
