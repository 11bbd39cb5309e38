#include "rave/plugins/linear_model.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rave {

LinearModel doppler_model(const Scan& scan, int dimensions) {
  LinearModel model;
  model.unknowns = dimensions;
  model.rows.reserve(scan.size() * static_cast<std::size_t>(dimensions));
  model.measurements = scan.doppler;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const double norm =
        std::sqrt(scan.x[i] * scan.x[i] + scan.y[i] * scan.y[i] + scan.z[i] * scan.z[i]);
    const double inv = norm > 0.0 ? 1.0 / norm : 0.0;
    model.rows.push_back(scan.x[i] * inv);
    model.rows.push_back(scan.y[i] * inv);
    if (dimensions == 3) model.rows.push_back(scan.z[i] * inv);
  }
  return model;
}

Mounting Mounting::planar(double x, double y, double yaw, double z) {
  Mounting m;
  m.rotation << std::cos(yaw), -std::sin(yaw), 0.0, std::sin(yaw), std::cos(yaw), 0.0, 0.0, 0.0,
      1.0;
  m.translation = Eigen::Vector3d(x, y, z);
  return m;
}

void append_rig_rows(LinearModel& model, const Scan& scan, const Mounting& mounting) {
  if (model.unknowns != 3 && model.unknowns != 6) {
    throw std::invalid_argument(
        "append_rig_rows: a rig model has 3 (vx, vy, wz) or 6 (v, w) "
        "unknowns, found " +
        std::to_string(model.unknowns));
  }
  const Eigen::Vector3d& l = mounting.translation;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3d p(scan.x[i], scan.y[i], scan.z[i]);
    const double norm = p.norm();
    const Eigen::Vector3d u =
        norm > 0.0 ? Eigen::Vector3d(mounting.rotation * p / norm) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d lever = l.cross(u);
    if (model.unknowns == 3) {
      model.rows.insert(model.rows.end(), {u.x(), u.y(), lever.z()});
    } else {
      model.rows.insert(model.rows.end(), {u.x(), u.y(), u.z(), lever.x(), lever.y(), lever.z()});
    }
    model.measurements.push_back(scan.doppler[i]);
  }
}

Eigen::Vector3d radar_velocity(const Mounting& mounting, const Solution& body_motion) {
  Eigen::Vector3d v, w;
  if (body_motion.size() == 3) {
    v = Eigen::Vector3d(body_motion(0), body_motion(1), 0.0);
    w = Eigen::Vector3d(0.0, 0.0, body_motion(2));
  } else {
    v = body_motion.head<3>();
    w = body_motion.tail<3>();
  }
  return mounting.rotation.transpose() * (v + w.cross(mounting.translation));
}

}  // namespace rave
