// rave/plugins/linear_model.hpp - building the linear models of ABI 1.1 on the host's side.
//
// A plugin with RAVE_CAPABILITY_LINEAR_MODEL solves n unknowns x from one row per detection,
// residual r_i = b_i + a_i . x (plugin.h, "ABI 1.1"). This header makes those rows:
//  - doppler_model: one radar, its own velocity (n = dimensions, a_i = p_i / |p_i|, b_i =
//    doppler_i): exactly the 1.0 Doppler model, so a plugin's answer to it equals its plain one;
//  - append_rig_rows: the detections of one radar of a rig, for the motion of the body it is
//    mounted on. A static point seen by a radar at lever arm l (body frame) of a body moving with
//    (v, w) has doppler = -u . (v + w x l) = -(u . v + w . (l x u)), u = R p / |p| the direction
//    in the body frame; so a_i = [u; l x u] for (v, w) (n = 6) and, for a planar body (vx, vy,
//    wz) with yaw-only mountings, a_i = [u_x, u_y, (l x u)_z] (n = 3), b_i = doppler_i.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "rave/plugins/client.hpp"
#include "rave/scan.hpp"

namespace rave {

// The rows and measurements of a linear model, owned; view() lends them to a request.
struct LinearModel {
  int unknowns = 0;                  // n, 1..RAVE_MAX_UNKNOWNS
  std::vector<double> rows;          // size() x n, row-major
  std::vector<double> measurements;  // b_i

  std::size_t size() const { return measurements.size(); }
  LinearModelView view() const { return {unknowns, rows, measurements}; }
};

// The Doppler model of one radar's scan as a linear model: n = dimensions (2 or 3), a_i =
// p_i / |p_i| (|p| over x, y, z as the SDK normalises; the z entry dropped in 2-D), b_i =
// doppler_i. Detections at the origin get a zero row.
LinearModel doppler_model(const Scan& scan, int dimensions);

// Where a radar sits on the body: p_body = rotation * p_radar + translation [m].
struct Mounting {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  // A radar at (x, y, z) turned by `yaw` [rad] about the body's z axis.
  static Mounting planar(double x, double y, double yaw, double z = 0.0);
};

// Appends the rows of `scan` (positions in the radar's frame) for the body motion: model.unknowns
// 3 = (vx, vy, wz), 6 = (vx, vy, vz, wx, wy, wz); see the header comment. Throws
// std::invalid_argument for any other number of unknowns.
void append_rig_rows(LinearModel& model, const Scan& scan, const Mounting& mounting);

// The velocity of the radar's own frame when the body moves with `body_motion` (n = 3: (vx, vy,
// wz), n = 6: (v, w)): R^T (v + w x l), what its Doppler measures.
Eigen::Vector3d radar_velocity(const Mounting& mounting, const Solution& body_motion);

}  // namespace rave
