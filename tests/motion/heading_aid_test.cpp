// The heading aid: the planar transform fit (planar_transform.hpp), planar ICP
// (scan_registration.hpp) and the yaw rate corrected by registered heading changes
// (heading_aid.hpp), on synthetic clouds and a simulated drive through a field of static objects.
#include "rave/motion/heading_aid.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "rave/eval/trajectory.hpp"
#include "rave/motion/dead_reckoning.hpp"
#include "rave/motion/kinematics.hpp"
#include "rave/motion/planar_transform.hpp"
#include "rave/motion/rig_estimator.hpp"
#include "rave/motion/trajectory_io.hpp"
#include "rave/sdk/random.hpp"
#include "test_rigs.hpp"
#include "tests/harness/shared_data.hpp"

namespace rave::motion {
namespace {

std::vector<Eigen::Vector2d> random_cloud(std::size_t count, sdk::SplitMix64& rng) {
  std::vector<Eigen::Vector2d> cloud;
  for (std::size_t i = 0; i < count; ++i) {
    cloud.emplace_back(rng.uniform(-60.0, 60.0), rng.uniform(0.0, 80.0));
  }
  return cloud;
}

TEST(PlanarTransformFit, RecoversAKnownTransformAndHonoursTheWeights) {
  sdk::SplitMix64 rng(11);
  const std::vector<Eigen::Vector2d> a = random_cloud(50, rng);
  const PlanarTransform truth{0.3, -2.0, 7.5};
  std::vector<Eigen::Vector2d> b;
  for (const Eigen::Vector2d& p : a) b.push_back(truth.apply(p));
  const PlanarTransform exact = fit_planar_transform(a, b);
  EXPECT_NEAR(exact.angle, 0.3, 1e-12);
  EXPECT_NEAR(exact.x, -2.0, 1e-9);
  EXPECT_NEAR(exact.y, 7.5, 1e-9);
  // Ten pairs moved 5 m: with unit weights they pull the fit off; weighted zero they drop out
  // and the fit is exact again.
  std::vector<double> weights(a.size(), 1.0);
  for (std::size_t i = 0; i < 10; ++i) {
    b[i] += Eigen::Vector2d(5.0, 0.0);
    weights[i] = 0.0;
  }
  EXPECT_GT(std::abs(fit_planar_transform(a, b).x - -2.0), 0.5);
  const PlanarTransform weighted = fit_planar_transform(a, b, weights);
  EXPECT_NEAR(weighted.angle, 0.3, 1e-12);
  EXPECT_NEAR(weighted.x, -2.0, 1e-9);
  EXPECT_NEAR(weighted.y, 7.5, 1e-9);
}

TEST(ScanRegistration, RecoversAKnownMotionFromAStartOffByADegreeAndHalfAMetre) {
  sdk::SplitMix64 rng(7);
  const PlanarTransform truth{0.02, 6.0, -0.4};
  std::vector<Eigen::Vector2d> target = random_cloud(400, rng), source;
  const Eigen::Rotation2Dd back(-truth.angle);
  for (const Eigen::Vector2d& p : target) {
    const Eigen::Vector2d noise(0.05 * rng.normal(), 0.05 * rng.normal());
    source.push_back(back * (p - Eigen::Vector2d(truth.x, truth.y)) + noise);
  }
  // A fifth of each cloud seen only once (movers, clutter).
  for (const Eigen::Vector2d& p : random_cloud(80, rng)) source.push_back(p);
  for (const Eigen::Vector2d& p : random_cloud(80, rng)) target.push_back(p);

  const auto found = register_clouds(source, target, {0.037, 5.5, 0.0});
  ASSERT_TRUE(found.has_value());
  // 400 pairs with 0.07 m of noise each over a cloud 60 m across: the angle to a few 1e-4 rad.
  EXPECT_NEAR(found->transform.angle, truth.angle, 5e-4);
  EXPECT_NEAR(found->transform.x, truth.x, 0.05);
  EXPECT_NEAR(found->transform.y, truth.y, 0.05);
  EXPECT_GE(found->matches, 350u);
}

TEST(ScanRegistration, RefusesUnrelatedCloudsAndTooFewPoints) {
  sdk::SplitMix64 rng(8);
  const auto a = random_cloud(400, rng), b = random_cloud(400, rng);
  EXPECT_FALSE(register_clouds(a, b, {}).has_value());
  const std::vector<Eigen::Vector2d> few(a.begin(), a.begin() + 10);
  EXPECT_FALSE(register_clouds(few, few, {}).has_value());
  EXPECT_TRUE(register_clouds(a, a, {}).has_value());
}

TEST(ScanRegistration, RefusesBadOptions) {
  RegistrationOptions o;
  o.end_gate = 3.0;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = {};
  o.iterations = 0;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = {};
  o.min_match_share = 1.5;
  EXPECT_THROW(validate(o), std::invalid_argument);
  EXPECT_NO_THROW(validate(RegistrationOptions{}));
}

// Body steps at 20 Hz for 10 s with wz(t) = truth(t) + error(t).
template <typename Truth, typename Error>
std::vector<BodyEstimate> body_with(Truth truth, Error error) {
  std::vector<BodyEstimate> body;
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.05 * k;
    body.push_back(planar_body_estimate(t, BodyStatus::ok,
                                        Eigen::Vector3d(8.0, 0.0, truth(t) + error(t)),
                                        Eigen::Matrix3d::Identity() * 1e-4));
  }
  return body;
}

// The dead-reckoned (Euler, dead_reckoning.hpp) heading of `body` at its step stamped t.
double heading_at(const std::vector<BodyEstimate>& body, double t) {
  for (const Pose2& pose : integrate(body)) {
    if (std::abs(pose.stamp - t) < 1e-9) return pose.yaw;
  }
  ADD_FAILURE() << "no step at " << t;
  return NAN;
}

TEST(HeadingAid, ExactHeadingChangesRemoveASlowYawRateError) {
  auto truth = [](double t) { return 0.05 * std::sin(0.5 * t); };
  auto error = [](double t) { return 0.01 + 0.008 * std::sin(0.4 * t); };
  const auto fused = body_with(truth, error);
  const auto exact = body_with(truth, [](double) { return 0.0; });
  std::vector<HeadingChange> changes;
  for (double from = 0.0; from + 1.0 <= 10.0 + 1e-9; from += 0.5) {
    changes.push_back({from, from + 1.0, heading_at(exact, from + 1.0) - heading_at(exact, from),
                       heading_at(fused, from + 1.0) - heading_at(fused, from), 100});
  }
  const auto corrected = correct_yaw_rate(fused, changes);
  ASSERT_EQ(corrected.size(), fused.size());
  double before = 0.0, after = 0.0;
  for (std::size_t k = 0; k < fused.size(); ++k) {
    const double w = exact[k].motion.angular.z();
    before += std::pow(fused[k].motion.angular.z() - w, 2);
    after += std::pow(corrected[k].motion.angular.z() - w, 2);
    // Only wz moves.
    EXPECT_EQ(corrected[k].motion.linear, fused[k].motion.linear);
    EXPECT_EQ(corrected[k].status, fused[k].status);
  }
  before = std::sqrt(before / fused.size());
  after = std::sqrt(after / fused.size());
  EXPECT_GT(before, 0.01);
  // Exact changes every 0.5 s pin the slow error down; what is left is the prior's pull at the
  // ends and the random walk's smoothing.
  EXPECT_LT(after, 0.15 * before) << before << " -> " << after;
}

TEST(HeadingAid, NoChangesOrFailedStepsLeaveTheMotionAsItWas) {
  auto fused = body_with([](double) { return 0.1; }, [](double) { return 0.0; });
  fused[40].status = BodyStatus::failed;
  fused[40].motion.angular.z() = NAN;
  const auto same = correct_yaw_rate(fused, {});
  for (std::size_t k = 0; k < fused.size(); ++k) {
    if (k != 40) {
      EXPECT_EQ(same[k].motion.angular.z(), fused[k].motion.angular.z()) << k;
    }
  }
  const std::vector<HeadingChange> one{{1.0, 2.0, 0.12, 0.1, 100}};
  const auto corrected = correct_yaw_rate(fused, one);
  EXPECT_EQ(corrected[40].status, BodyStatus::failed);
  EXPECT_TRUE(std::isnan(corrected[40].motion.angular.z()));
  EXPECT_GT(corrected[30].motion.angular.z(), 0.1);  // the change says 0.02 rad more over 1 s
}

TEST(HeadingAid, RefusesBadOptions) {
  HeadingAidOptions o;
  o.interval = 0.75;  // not a whole multiple of key_spacing 0.5
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = {};
  o.angle_sigma = 0.0;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = {};
  o.registration.huber = -1.0;
  EXPECT_THROW(validate(o), std::invalid_argument);
  EXPECT_NO_THROW(validate(HeadingAidOptions{}));
}

// A drive at constant (v, w) through a field of poles: the pose at time t.
constexpr double kSpeed = 8.0, kYawRate = 0.05;
Eigen::Vector3d true_pose(double t) {
  const double yaw = kYawRate * t;
  return {kSpeed / kYawRate * std::sin(yaw), kSpeed / kYawRate * (1.0 - std::cos(yaw)), yaw};
}

// Every radar of `rig` at 13 Hz (radar r 25 ms after radar 0) for `seconds`: the poles within
// 3-70 m and +-75 deg of its boresight, 5 cm of position and 0.03 m/s of Doppler noise.
std::vector<RigScan> drive(const Rig& rig, double seconds, sdk::SplitMix64& rng) {
  std::vector<Eigen::Vector2d> poles;
  for (int i = 0; i < 600; ++i) poles.emplace_back(rng.uniform(-80, 140), rng.uniform(-60, 90));
  const Eigen::Vector3d motion(kSpeed, 0.0, kYawRate);
  std::vector<RigScan> scans;
  for (int k = 0; 0.077 * k < seconds; ++k) {
    for (std::size_t r = 0; r < rig.radars.size(); ++r) {
      const RadarMount& mount = rig.radars[r];
      RigScan& s = scans.emplace_back();
      s.radar = static_cast<uint32_t>(r);
      s.scan.stamp = 0.077 * k + 0.025 * static_cast<double>(r);
      const Eigen::Vector3d pose = true_pose(s.scan.stamp);
      for (const Eigen::Vector2d& pole : poles) {
        const Eigen::Vector2d car =
            Eigen::Rotation2Dd(-pose.z()) * (pole - pose.head<2>()) - mount.translation.head<2>();
        const Eigen::Vector2d p = Eigen::Rotation2Dd(-mount.yaw) * car;
        if (p.norm() < 3.0 || p.norm() > 70.0 || std::abs(std::atan2(p.y(), p.x())) > 1.3) {
          continue;
        }
        s.scan.x.push_back(p.x() + 0.05 * rng.normal());
        s.scan.y.push_back(p.y() + 0.05 * rng.normal());
        s.scan.z.push_back(0.0);
        s.scan.doppler.push_back(planar_doppler_row(mount, p.normalized()).dot(motion) +
                                 0.03 * rng.normal());
      }
    }
  }
  return scans;
}

TEST(HeadingAid, RegisteredPolesMeasureTheTrueHeadingChangeAndCorrectABiasedYawRate) {
  sdk::SplitMix64 rng(11);
  const Rig rig = test::three_radars();
  const std::vector<RigScan> scans = drive(rig, 6.0, rng);
  // The fusion's yaw rate 0.01 rad/s too high (a mounting error's kind of bias).
  std::vector<BodyEstimate> fused;
  for (const RigScan& s : scans) {
    fused.push_back(planar_body_estimate(s.scan.stamp, BodyStatus::ok,
                                         Eigen::Vector3d(kSpeed, 0.0, kYawRate + 0.01),
                                         Eigen::Matrix3d::Identity() * 1e-4));
  }
  std::vector<HeadingChange> changes;
  const auto aided = aid_heading(rig, scans, fused, {}, &changes);
  ASSERT_GE(changes.size(), 8u);
  for (const HeadingChange& c : changes) {
    EXPECT_NEAR(c.to - c.from, 1.0, 1e-9);
    EXPECT_NEAR(c.predicted, (kYawRate + 0.01) * 1.0, 1e-9);
    // 5 cm of noise on poles 10-70 m away: well under the 0.003 rad the aid assumes.
    EXPECT_NEAR(c.measured, kYawRate * 1.0, 1e-3);
  }
  // Away from the ends, where the prior holds part of the correction back.
  for (const BodyEstimate& e : aided) {
    if (e.stamp > 1.5 && e.stamp < 4.5) {
      EXPECT_NEAR(e.motion.angular.z(), kYawRate, 2e-3);
    }
  }
}

// The truth's heading change over [from, to] (its poses interpolated, eval/trajectory.hpp).
double truth_heading_change(const std::vector<VehicleSample>& truth, double from, double to) {
  Pose2 a, b;
  EXPECT_TRUE(interpolate_vehicle_pose(truth, from, a) && interpolate_vehicle_pose(truth, to, b));
  return relative_pose(a, b).yaw;
}

struct ChangeErrors {
  std::size_t changes = 0;
  double measured_rms = 0.0, predicted_rms = 0.0;  // [rad] against the truth's poses
};

// A recorded rig's heading changes, registered on the truth's own motion (vehicle.csv's speed
// and yaw rate) with `bias` added to its yaw rate, scored against the truth's poses. The radars'
// clocks moved by `time_offset` (RadarScenes' radars run 0.1 s behind its odometry).
ChangeErrors registered_against_truth(const std::filesystem::path& rig_file, double bias,
                                      double time_offset = 0.0) {
  Rig rig = load_rig(rig_file);
  for (RadarMount& mount : rig.radars) mount.time_offset += time_offset;
  const auto truth = read_vehicle_csv(rig_file.parent_path() / "vehicle.csv");
  std::vector<BodyEstimate> body = body_from_vehicle(truth);
  for (BodyEstimate& e : body) e.motion.angular.z() += bias;
  const RigScans raw = read_rig_scans(rig);
  const std::vector<RigScan> scans = gate_rig_scans(PipelineOptions{}, raw.scans);
  ChangeErrors out;
  for (const HeadingChange& c : measure_heading_changes(rig, scans, body)) {
    const double change = truth_heading_change(truth, c.from, c.to);
    out.measured_rms += std::pow(c.measured - change, 2);
    out.predicted_rms += std::pow(c.predicted - change, 2);
    ++out.changes;
  }
  out.measured_rms = std::sqrt(out.measured_rms / std::max<std::size_t>(out.changes, 1));
  out.predicted_rms = std::sqrt(out.predicted_rms / std::max<std::size_t>(out.changes, 1));
  return out;
}

TEST(HeadingAid, RegistersTheCommittedNuScenesExcerptsHeadingChange) {
  // 1.5 s of the front and left radars of scene-0061: one or two changes.
  const ChangeErrors e = registered_against_truth(
      std::filesystem::path(RAVE_TEST_DATA_DIR) / "nuscenes_0061_rig_excerpt/radars.toml", 0.03);
  ASSERT_GE(e.changes, 1u);
  EXPECT_NEAR(e.predicted_rms, 0.03, 0.003);  // the added bias, over 1 s
  // Two radars instead of five and one or two changes: 0.008 rad, against 0.002-0.003 RMS on
  // the full rigs; a registration that kept the start would be 0.03 off.
  EXPECT_LT(e.measured_rms, 0.008);
}

TEST(HeadingAid, RegistersTheRecordedRigsHeadingChanges) {
  const std::filesystem::path shared = rave::test::shared_data_dir();
  if (!std::filesystem::exists(shared / "nuscenes_0061/radars.toml")) {
    GTEST_SKIP() << "no shared data at " << shared << ": the committed excerpt covers this";
  }
  for (const char* rig : {"nuscenes_0061", "nuscenes_0103", "radarscenes_108"}) {
    SCOPED_TRACE(rig);
    const double clock = std::string(rig) == "radarscenes_108" ? -0.1 : 0.0;
    const ChangeErrors e = registered_against_truth(shared / rig / "radars.toml", 0.02, clock);
    EXPECT_GE(e.changes, 30u);
    EXPECT_GT(e.predicted_rms, 0.015);
    // Measured 0.0016-0.0030 rad on the fused motion (docs/vehicle-motion.md); 0.005 leaves room
    // without letting a registration that ignores the clouds (0.02 off) through.
    EXPECT_LT(e.measured_rms, 0.005);
  }
}

}  // namespace
}  // namespace rave::motion
