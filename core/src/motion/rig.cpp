#include "rave/motion/rig.hpp"

#include <toml++/toml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "rave/error.hpp"

namespace rave::motion {

namespace {

std::string describe(const toml::node& node) {
  std::ostringstream s;
  switch (node.type()) {
    case toml::node_type::string:
      return "the string \"" + *node.value<std::string>() + "\"";
    case toml::node_type::integer:
      return "the integer " + std::to_string(*node.value<int64_t>());
    case toml::node_type::floating_point:
      s << "the number " << *node.value<double>();
      return s.str();
    case toml::node_type::boolean:
      return *node.value<bool>() ? "true" : "false";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}

// Reads the keys of one [[radar]] table, each once, and refuses the ones nobody asked for.
class RadarTableReader {
 public:
  RadarTableReader(const toml::table& table, std::size_t index, std::string file)
      : table_(table), prefix_("radar[" + std::to_string(index) + "]"), file_(std::move(file)) {}

  double number(const char* key, bool required) {
    const toml::node* node = find(key, required, "a number");
    if (node == nullptr) return 0.0;
    std::optional<double> value;
    if (node->is_floating_point()) value = *node->value<double>();
    if (node->is_integer()) value = static_cast<double>(*node->value<int64_t>());
    if (!value || !std::isfinite(*value)) fail(*node, key, "a finite number", describe(*node));
    return *value;
  }

  std::string text(const char* key) {
    const toml::node* node = find(key, true, "a non-empty string");
    if (!node->is_string() || node->value<std::string>()->empty()) {
      fail(*node, key, "a non-empty string", describe(*node));
    }
    return *node->value<std::string>();
  }

  void finish() const {
    for (auto&& [key, node] : table_) {
      if (read_.count(std::string(key.str())) != 0) continue;
      throw InputError(file_ + ":" + std::to_string(key.source().begin.line) + ": unknown key '" +
                       prefix_ + "." + std::string(key.str()) +
                       "'; a [[radar]] has name, folder, x, y, z, yaw and optionally roll, pitch");
    }
  }

  [[noreturn]] void fail(const toml::node& node, std::string_view key, const std::string& expected,
                         const std::string& found) const {
    throw InputError(file_ + ":" + std::to_string(node.source().begin.line) + ": key '" + prefix_ +
                     "." + std::string(key) + "': expected " + expected + ", found " + found);
  }

 private:
  const toml::node* find(const char* key, bool required, const char* expected) {
    read_.insert(key);
    const toml::node* node = table_.get(key);
    if (node == nullptr && required) {
      throw InputError(file_ + ":" + std::to_string(table_.source().begin.line) + ": key '" +
                       prefix_ + "." + key + "': expected " + expected + ", found nothing");
    }
    return node;
  }

  const toml::table& table_;
  std::string prefix_;
  std::string file_;
  std::set<std::string> read_;
};

RadarMount read_radar(const toml::table& table, std::size_t index, const std::string& file,
                      const std::filesystem::path& base) {
  RadarTableReader reader(table, index, file);
  RadarMount mount;
  mount.name = reader.text("name");
  mount.folder = base / reader.text("folder");
  mount.translation = {reader.number("x", true), reader.number("y", true),
                       reader.number("z", true)};
  mount.yaw = reader.number("yaw", true);
  mount.roll = reader.number("roll", false);
  mount.pitch = reader.number("pitch", false);
  reader.finish();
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
  const std::string file = name.string();
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw InputError(file + ":" + std::to_string(e.source().begin.line) +
                     ": invalid TOML: " + std::string(e.description()));
  }
  for (auto&& [key, node] : root) {
    if (key.str() == "radar") continue;
    throw InputError(file + ":" + std::to_string(key.source().begin.line) + ": unknown key '" +
                     std::string(key.str()) + "'; a rig file holds only [[radar]] tables");
  }
  const toml::array* radars = root.get("radar") ? root.get("radar")->as_array() : nullptr;
  if (radars == nullptr || radars->empty()) {
    throw InputError(file + ": expected at least one [[radar]] table, found " +
                     (root.get("radar") ? describe(*root.get("radar")) : std::string("none")));
  }
  Rig rig;
  rig.file = name;
  for (std::size_t i = 0; i < radars->size(); ++i) {
    const toml::node& node = *radars->get(i);
    if (!node.is_table()) {
      throw InputError(file + ":" + std::to_string(node.source().begin.line) + ": radar[" +
                       std::to_string(i) + "]: expected a [[radar]] table, found " +
                       describe(node));
    }
    RadarMount mount = read_radar(*node.as_table(), i, file, name.parent_path());
    for (const RadarMount& other : rig.radars) {
      if (other.name == mount.name) {
        throw InputError(file + ":" + std::to_string(node.source().begin.line) + ": key 'radar[" +
                         std::to_string(i) + "].name': expected a unique name, found \"" +
                         mount.name + "\" a second time");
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
