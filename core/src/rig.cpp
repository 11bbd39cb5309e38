// The rig and its radars.toml (rave/rig.hpp).
#include "rave/rig.hpp"

#include <toml++/toml.h>

#include <Eigen/Geometry>
#include <cassert>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "rave/config/toml_table.hpp"
#include "rave/error.hpp"
#include "rave/io/number_format.hpp"

namespace rave {

namespace {

// A mounting number, finite (the TOML layer refuses NaN; toml++ also reads "inf" as a number).
std::optional<double> mounting_number(TomlTable& table, std::string_view key) {
  const std::optional<double> value = table.number(key);
  if (value && !std::isfinite(*value)) table.fail(key, "a finite number", "an infinite one");
  return value;
}

double required_number(TomlTable& table, std::string_view key) {
  const std::optional<double> value = mounting_number(table, key);
  if (!value) table.fail(key, "a number", "nothing");
  return *value;
}

RadarMount read_radar(TomlTable& table, const std::filesystem::path& base) {
  RadarMount mount;
  mount.name = table.require_string("name");
  mount.folder = base / table.require_string("folder");
  mount.translation = {required_number(table, "x"), required_number(table, "y"),
                       required_number(table, "z")};
  mount.yaw = required_number(table, "yaw");
  mount.roll = mounting_number(table, "roll").value_or(0.0);
  mount.pitch = mounting_number(table, "pitch").value_or(0.0);
  mount.time_offset = table.number("time_offset", {-kMaxTimeOffset, kMaxTimeOffset}).value_or(0.0);
  table.finish();
  mount.rotation = mount_rotation(mount.roll, mount.pitch, mount.yaw);
  return mount;
}

}  // namespace

Eigen::Matrix3d mount_rotation(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

RadarMount make_mount(std::string name, const Eigen::Vector3d& translation, double yaw,
                      double pitch, double roll) {
  RadarMount mount;
  mount.folder = name;
  mount.name = std::move(name);
  mount.translation = translation;
  mount.roll = roll;
  mount.pitch = pitch;
  mount.yaw = yaw;
  mount.rotation = mount_rotation(roll, pitch, yaw);
  return mount;
}

Eigen::Vector3d radar_velocity_on_vehicle(const RadarMount& mount, double speed, double yaw_rate) {
  assert(mount.planar());
  const double vx = speed - yaw_rate * mount.translation.y();
  const double vy = yaw_rate * mount.translation.x();
  const double c = std::cos(mount.yaw), s = std::sin(mount.yaw);
  return {c * vx + s * vy, -s * vx + c * vy, 0.0};
}

const RadarMount& Rig::radar(const std::string& name) const { return radars[index_of(name)]; }

std::size_t Rig::index_of(const std::string& name) const {
  std::string names;
  for (std::size_t i = 0; i < radars.size(); ++i) {
    if (radars[i].name == name) return i;
    names += (names.empty() ? "" : ", ") + radars[i].name;
  }
  throw InputError(file.string() + ": expected a radar named '" + name + "', found only " + names);
}

Rig parse_rig(const std::string& text, const std::filesystem::path& name) {
  const toml::table document = parse_toml(text, name.string());
  TomlTable root(document, name.string());
  root.node("radar");
  root.finish("key");  // a rig file holds only [[radar]] tables
  Rig rig;
  rig.file = name;
  for (TomlTable& table : root.tables("radar", true)) {
    RadarMount mount = read_radar(table, name.parent_path());
    for (const RadarMount& other : rig.radars) {
      if (other.name == mount.name) {
        table.fail("name", "a unique name", "\"" + mount.name + "\" a second time");
      }
    }
    rig.radars.push_back(std::move(mount));
  }
  return rig;
}

Rig load_rig(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open the rig file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_rig(text.str(), file);
}

std::string format_rig_toml(const Rig& rig, std::string_view comment) {
  std::string text =
      "# " + std::string(comment) +
      "\n# Radar mounting poses in the car frame (x forward, y left, z up; yaw in rad).\n";
  for (const RadarMount& m : rig.radars) {
    text += "\n[[radar]]\nname = \"" + m.name + "\"\nfolder = \"" + m.name + "\"\n";
    std::vector<std::pair<const char*, double>> values = {{"x", m.translation.x()},
                                                          {"y", m.translation.y()},
                                                          {"z", m.translation.z()},
                                                          {"yaw", m.yaw}};
    if (m.roll != 0.0) values.emplace_back("roll", m.roll);
    if (m.pitch != 0.0) values.emplace_back("pitch", m.pitch);
    if (m.time_offset != 0.0) values.emplace_back("time_offset", m.time_offset);
    for (const auto& [key, value] : values) {
      text += std::string(key) + " = ";
      const std::size_t start = text.size();
      io::append_shortest(text, value);
      // TOML floats need a fraction or an exponent: "3" would be an integer.
      if (text.find_first_of(".e", start) == std::string::npos) text += ".0";
      text += '\n';
    }
  }
  return text;
}

}  // namespace rave
