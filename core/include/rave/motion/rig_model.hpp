// rave/motion/rig_model.hpp - the detections of all radars of a rig as one linear model of the
// body motion (the multi-radar robust problem of issue 14).
//
// A static detection i of radar r, direction u_i in the radar frame and Doppler d_i, measures
// the body motion x at the car-frame origin (kinematics.hpp, Kellner et al., ICRA 2014, eq. 3):
//
//     d_i = row_i . x,   row_i = doppler_row(mount_r, u_i)   (planar: planar_doppler_row)
//
// In the ABI's form (rave/plugin.h: residual r_i = b_i + a_i . x) a_i = -row_i and b_i = d_i.
// For one radar at the origin with R = I this is the 1.0 Doppler model (a_i = p_i / |p_i|), so
// every rejector and solver that serves a linear model reads a rig the way it reads one radar.
//
// The unknowns (BodyAxes): `planar` x = (vx, vy, wz) for 2-D radars on a planar rig (every
// mount has roll = pitch = 0 and every detection z = 0: a 2-D radar sees nothing of vz, wx,
// wy); `full` x = (vx, vy, vz, wx, wy, wz) otherwise.
//
// Time: the radars are asynchronous. A model holds the scans of a window around one output
// time t, each scan's rows propagated to t with the motion model's rate of change xdot
// (x(s) = x(t) + (s - t) xdot, so b_i -> b_i + (s - t) a_i . xdot); with xdot = 0 this is the
// constant-motion assumption within the window. docs/vehicle-motion.md measures both.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "rave/plugins/client.hpp"
#include "rave/rig.hpp"
#include "rave/scan.hpp"

namespace rave::motion {

enum class BodyAxes { planar, full };

// 3 for planar, 6 for full.
constexpr int unknown_count(BodyAxes axes) { return axes == BodyAxes::planar ? 3 : 6; }

// The axes a rig's scans allow: planar when every mount is planar and every detection has z = 0.
BodyAxes rig_axes(const Rig& rig, std::span<const std::vector<Scan>> scans);

// The indices of the unknowns in the 6-vector (v, w): (0, 1, 5) planar, 0..5 full.
std::span<const int> body_axes_indices(BodyAxes axes);

// Whether unknown `k` (0-based, in the order of body_axes_indices) is an angular rate (of w)
// rather than a speed (of v).
bool is_angular_unknown(BodyAxes axes, int k);

class RigModel {
 public:
  explicit RigModel(BodyAxes axes = BodyAxes::planar) : axes_(axes) {}

  BodyAxes axes() const { return axes_; }
  int unknowns() const { return unknown_count(axes_); }
  std::size_t size() const { return measurements_.size(); }
  bool empty() const { return measurements_.empty(); }

  void clear();
  // Appends every detection of `scan` (radar `radar` of the rig, mounted at `mount`), its rows
  // propagated by `offset` = s - t [s] with the rate `rate` (unknowns() values, or empty: none).
  // Detections at the origin carry no direction and are skipped (the gate removes them first).
  void add_scan(const RadarMount& mount, uint32_t radar, const Scan& scan, double offset = 0.0,
                const Solution& rate = {});

  // The model for the plugin calls; valid while this object is alive and unchanged.
  LinearModelView view() const;
  // The detections in the car frame (position t + R p, Doppler, SNR when every scan has it),
  // row by row: the `scan` of the plugin calls that the model's rows belong to.
  const Scan& detections() const { return detections_; }
  // The radar (index into Rig::radars) of each row.
  std::span<const uint32_t> radar_of_row() const { return radar_; }
  // Row i's a_i (unknowns() values).
  std::span<const double> row(std::size_t i) const;
  double measurement(std::size_t i) const { return measurements_[i]; }

 private:
  BodyAxes axes_;
  std::vector<double> rows_;          // size() x unknowns(), row-major
  std::vector<double> measurements_;  // b_i
  std::vector<uint32_t> radar_;
  Scan detections_;
  bool every_scan_has_snr_ = true;
};

}  // namespace rave::motion
