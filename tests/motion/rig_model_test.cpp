#include "rave/motion/rig_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rave/motion/kinematics.hpp"

namespace rave::motion {
namespace {

Rig two_radars(double pitch = 0.0) {
  return parse_rig(R"(
[[radar]]
name = "front"
folder = "f"
x = 3.4
y = 0
z = 0.5
yaw = 0.01
[[radar]]
name = "rear_left"
folder = "r"
x = -0.56
y = 0.63
z = 0.53
yaw = 3.04
pitch = )" + std::to_string(pitch) +
                       "\n",
                   "rig.toml");
}

// A scan of static detections seen by `mount` while the body moves with (v, w).
Scan static_scan(const RadarMount& mount, const BodyMotion& body, double stamp, bool planar) {
  Scan scan;
  scan.stamp = stamp;
  const Eigen::Vector3d v_radar = radar_velocity(mount, body);
  for (int i = 0; i < 12; ++i) {
    const double azimuth = -1.2 + 0.2 * i, elevation = planar ? 0.0 : 0.05 * (i % 5 - 2);
    const double range = 5.0 + i;
    const Eigen::Vector3d p =
        range * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
    scan.x.push_back(p.x());
    scan.y.push_back(p.y());
    scan.z.push_back(p.z());
    scan.doppler.push_back(-p.normalized().dot(v_radar));
    scan.snr.push_back(10.0 + i);
  }
  return scan;
}

Solution planar_state(const BodyMotion& body) {
  Solution x(3);
  x << body.linear.x(), body.linear.y(), body.angular.z();
  return x;
}

double max_residual(const RigModel& model, const Solution& x) {
  double worst = 0.0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    const Eigen::Map<const Solution> a(model.row(i).data(), model.unknowns());
    worst = std::max(worst, std::abs(model.measurement(i) + a.dot(x)));
  }
  return worst;
}

TEST(RigModel, PlanarRowsHaveZeroResidualAtTheTrueMotion) {
  const Rig rig = two_radars();
  BodyMotion body;
  body.linear = {8.0, 0.1, 0.0};
  body.angular = {0.0, 0.0, 0.3};
  RigModel model(BodyAxes::planar);
  for (uint32_t r = 0; r < 2; ++r)
    model.add_scan(rig.radars[r], r, static_scan(rig.radars[r], body, 0, true));
  ASSERT_EQ(model.size(), 24u);
  EXPECT_EQ(model.unknowns(), 3);
  EXPECT_LT(max_residual(model, planar_state(body)), 1e-12);
  // A wrong yaw rate shows: the lever arms make the rows depend on wz.
  Solution wrong = planar_state(body);
  wrong(2) += 0.05;
  EXPECT_GT(max_residual(model, wrong), 0.05);
  EXPECT_EQ(model.radar_of_row()[0], 0u);
  EXPECT_EQ(model.radar_of_row()[23], 1u);
}

TEST(RigModel, RowsAreTheKinematicsDopplerRows) {
  const Rig rig = two_radars();
  const Scan scan = static_scan(rig.radars[1], BodyMotion{}, 0, true);
  RigModel model(BodyAxes::planar);
  model.add_scan(rig.radars[1], 1, scan);
  const auto row = planar_doppler_row(rig.radars[1], {scan.x[3], scan.y[3]});
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(model.row(3)[std::size_t(k)], -row(k));
  EXPECT_DOUBLE_EQ(model.measurement(3), scan.doppler[3]);
}

TEST(RigModel, DetectionsAreInTheCarFrameWithTheirSnr) {
  const Rig rig = two_radars();
  const Scan scan = static_scan(rig.radars[0], BodyMotion{}, 0, true);
  RigModel model(BodyAxes::planar);
  model.add_scan(rig.radars[0], 0, scan);
  const Eigen::Vector3d expected =
      rig.radars[0].translation + rig.radars[0].rotation * Eigen::Vector3d(scan.x[2], scan.y[2], 0);
  EXPECT_NEAR(model.detections().x[2], expected.x(), 1e-12);
  EXPECT_NEAR(model.detections().y[2], expected.y(), 1e-12);
  EXPECT_NEAR(model.detections().z[2], expected.z(), 1e-12);
  ASSERT_EQ(model.detections().snr.size(), model.size());
  Scan without_snr = scan;
  without_snr.snr.clear();
  model.add_scan(rig.radars[0], 0, without_snr);
  EXPECT_TRUE(model.detections().snr.empty());  // SNR for every row or for none
  EXPECT_EQ(model.view().rows.size(), model.size() * 3);
}

TEST(RigModel, FullRowsSeeEveryAxis) {
  const Rig rig = two_radars(0.1);
  BodyMotion body;
  body.linear = {6.0, -0.2, 0.3};
  body.angular = {0.02, -0.03, 0.2};
  std::vector<std::vector<Scan>> scans(2);
  for (uint32_t r = 0; r < 2; ++r) scans[r].push_back(static_scan(rig.radars[r], body, 0, false));
  ASSERT_EQ(rig_axes(rig, scans), BodyAxes::full);
  RigModel model(BodyAxes::full);
  for (uint32_t r = 0; r < 2; ++r) model.add_scan(rig.radars[r], r, scans[r][0]);
  Solution x(6);
  x << body.linear, body.angular;
  EXPECT_LT(max_residual(model, x), 1e-12);
}

TEST(RigModel, AxesArePlanarOnlyForPlanarMountsAndScans) {
  const Rig rig = two_radars();
  std::vector<std::vector<Scan>> scans(2);
  scans[0].push_back(static_scan(rig.radars[0], BodyMotion{}, 0, true));
  EXPECT_EQ(rig_axes(rig, scans), BodyAxes::planar);
  scans[1].push_back(static_scan(rig.radars[1], BodyMotion{}, 0, false));
  EXPECT_EQ(rig_axes(rig, scans), BodyAxes::full);
  EXPECT_EQ(rig_axes(two_radars(0.1), {}), BodyAxes::full);
}

TEST(RigModel, PropagatedRowsMeasureTheMotionAtTheStepTime) {
  const Rig rig = two_radars();
  BodyMotion at_step;
  at_step.linear = {8.0, 0.0, 0.0};
  at_step.angular = {0.0, 0.0, 0.2};
  Solution rate(3);
  rate << 1.5, 0.0, 0.4;  // accelerating into a turn
  // The scan is 30 ms after the step: it saw the motion of then.
  const double offset = 0.03;
  BodyMotion at_scan = at_step;
  at_scan.linear.x() += offset * rate(0);
  at_scan.angular.z() += offset * rate(2);
  const Scan scan = static_scan(rig.radars[0], at_scan, offset, true);
  RigModel propagated(BodyAxes::planar), constant(BodyAxes::planar);
  propagated.add_scan(rig.radars[0], 0, scan, offset, rate);
  constant.add_scan(rig.radars[0], 0, scan, offset);
  EXPECT_LT(max_residual(propagated, planar_state(at_step)), 1e-12);
  EXPECT_GT(max_residual(constant, planar_state(at_step)), 0.02);
}

TEST(RigModel, SkipsDetectionsAtTheOrigin) {
  const Rig rig = two_radars();
  Scan scan = static_scan(rig.radars[0], BodyMotion{}, 0, true);
  scan.x[0] = scan.y[0] = scan.z[0] = 0.0;
  RigModel model(BodyAxes::planar);
  model.add_scan(rig.radars[0], 0, scan);
  EXPECT_EQ(model.size(), scan.size() - 1);
  model.clear();
  EXPECT_TRUE(model.empty());
}

}  // namespace
}  // namespace rave::motion
