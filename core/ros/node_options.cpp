#include "node_options.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "rave/error.hpp"

namespace rave::ros_node {

namespace {

std::string where(const ros::NodeHandle& node, const std::string& name) {
  return "parameter " + node.resolveName(name);
}

io::CloudFieldMap read_fields(const ros::NodeHandle& node) {
  std::string preset_name;
  node.param<std::string>("fields", preset_name, "");
  io::CloudFieldMap map;
  if (!preset_name.empty()) {
    std::string names;
    for (const io::BagFieldPreset& preset : io::bag_field_presets()) {
      if (preset.name == preset_name) map = io::field_map(preset);
      names += (names.empty() ? "" : ", ") + preset.name;
    }
    if (map.doppler.empty()) {
      throw InputError(where(node, "fields") + ": expected one of " + names + ", found '" +
                       preset_name + "'");
    }
  }
  // An explicit map overrides the preset's names one by one.
  node.param<std::string>("field_x", map.x, map.x);
  node.param<std::string>("field_y", map.y, map.y);
  node.param<std::string>("field_z", map.z, map.z);
  node.param<std::string>("field_doppler", map.doppler, map.doppler);
  node.param<std::string>("field_snr", map.snr, map.snr);
  if (map.doppler.empty()) {
    throw InputError(
        where(node, "fields") +
        ": expected a preset (irs, coloradar, ti_mmwave) or ~field_doppler, found neither");
  }
  int sign = 1;
  node.param("doppler_sign", sign, 1);
  if (sign != 1 && sign != -1) {
    throw InputError(where(node, "doppler_sign") +
                     ": expected 1 (range rate, positive receding) or -1, found " +
                     std::to_string(sign));
  }
  map.negate_doppler = sign == -1;
  if (map.origin.empty() || node.hasParam("field_doppler"))
    map.origin = "the node's ~field_* parameters";
  return map;
}

std::vector<double> read_vector(const ros::NodeHandle& node, const std::string& name,
                                std::vector<double> fallback) {
  if (!node.hasParam(name)) return fallback;
  std::vector<double> values;
  if (!node.getParam(name, values) || values.size() != fallback.size()) {
    throw InputError(where(node, name) + ": expected a list of " + std::to_string(fallback.size()) +
                     " numbers");
  }
  return values;
}

// The radar's mount in the body frame. Its roll, pitch and yaw (R = Rz(yaw) Ry(pitch) Rx(roll),
// rig.hpp) are those of the quaternion's R, so that RadarMount::planar() tells the truth.
rave::RadarMount read_mount(const ros::NodeHandle& node) {
  const std::vector<double> t = read_vector(node, "radar_translation", {0, 0, 0});
  const std::vector<double> q = read_vector(node, "radar_rotation", {0, 0, 0, 1});
  const Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);
  rave::RadarMount m;
  m.name = "radar";
  m.translation = Eigen::Vector3d(t[0], t[1], t[2]);
  if (!m.translation.allFinite() || !(rotation.norm() > 1e-9)) {
    throw InputError(where(node, "radar_rotation") +
                     ": expected a finite translation and a non-zero quaternion [qx,qy,qz,qw]");
  }
  m.rotation = rotation.normalized().toRotationMatrix();
  m.pitch = std::asin(std::clamp(-m.rotation(2, 0), -1.0, 1.0));
  m.roll = std::atan2(m.rotation(2, 1), m.rotation(2, 2));
  m.yaw = std::atan2(m.rotation(1, 0), m.rotation(0, 0));
  return m;
}

}  // namespace

NodeOptions read_node_options(const ros::NodeHandle& node) {
  NodeOptions o;
  if (!node.getParam("config", o.config) || o.config.empty()) {
    throw InputError(where(node, "config") +
                     ": expected the pipeline's TOML file (e.g. configs/default.toml), found none");
  }
  o.fields = read_fields(node);
  node.param<std::string>("frame_id", o.frame_id, "");
  node.param("queue_size", o.queue_size, o.queue_size);
  if (o.queue_size < 1) {
    throw InputError(where(node, "queue_size") + ": expected >= 1, found " +
                     std::to_string(o.queue_size));
  }
  node.param("publish_clouds", o.publish_clouds, false);
  node.param("drop_invalid_points", o.drop_invalid_points, false);
  node.param("diagnostics_period", o.diagnostics_period, o.diagnostics_period);
  if (!(o.diagnostics_period > 0.0)) {
    throw InputError(where(node, "diagnostics_period") + ": expected > 0 s, found " +
                     std::to_string(o.diagnostics_period));
  }
  node.param<std::string>("body_frame_id", o.body_frame_id, "");
  o.mount = read_mount(node);
  node.param("use_imu", o.use_imu, false);
  node.param("imu_max_age", o.imu_max_age, o.imu_max_age);
  node.param("warm_up_lead", o.warm_up_lead, o.warm_up_lead);
  if (!(o.warm_up_lead >= 0.0 && o.warm_up_lead <= 0.1)) {
    throw InputError(where(node, "warm_up_lead") + ": expected 0 (off) to 0.1 s, found " +
                     std::to_string(o.warm_up_lead));
  }
  return o;
}

}  // namespace rave::ros_node
