#include "rave/motion/rig.hpp"

#include <toml++/toml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "rave/config/toml_table.hpp"
#include "rave/error.hpp"

namespace rave::motion {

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

}  // namespace rave::motion
