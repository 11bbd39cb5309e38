#include "rave/motion/trajectory_io.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

#include "rave/error.hpp"
#include "rave/io/atomic_file.hpp"
#include "rave/io/csv.hpp"
#include "rave/io/number_parse.hpp"

namespace rave::motion {

namespace {

void require_increasing(const io::CsvReader& csv, double previous, double stamp, bool first) {
  if (!first && stamp <= previous) {
    throw InputError(csv.where() + "column 'stamp': expected a stamp after " +
                     std::to_string(previous) + ", found " + std::to_string(stamp));
  }
}

// Splits a TUM line into 8 finite numbers; throws naming the line.
void parse_tum_line(std::string_view line, const std::string& where, double (&values)[8]) {
  std::size_t position = 0;
  for (int k = 0; k < 8; ++k) {
    while (position < line.size() && (line[position] == ' ' || line[position] == '\t')) ++position;
    std::size_t end = position;
    while (end < line.size() && line[end] != ' ' && line[end] != '\t') ++end;
    const std::string_view field = line.substr(position, end - position);
    const std::optional<double> value = io::parse_number<double>(field);
    if (!value || !std::isfinite(*value)) {
      throw InputError(where + "field " + std::to_string(k + 1) +
                       " of 'stamp x y z qx qy qz qw': expected a finite number, found '" +
                       std::string(field) + "'");
    }
    values[k] = *value;
    position = end;
  }
  while (position < line.size() &&
         (line[position] == ' ' || line[position] == '\t' || line[position] == '\r')) {
    ++position;
  }
  if (position != line.size()) {
    throw InputError(where + "expected 8 fields 'stamp x y z qx qy qz qw', found more");
  }
}

}  // namespace

double wrap_angle(double angle) {
  angle = std::remainder(angle, 2.0 * std::numbers::pi);
  return angle <= -std::numbers::pi ? angle + 2.0 * std::numbers::pi : angle;
}

Pose2 relative_pose(const Pose2& from, const Pose2& to) {
  const double dx = to.x - from.x, dy = to.y - from.y;
  const double c = std::cos(from.yaw), s = std::sin(from.yaw);
  return {to.stamp - from.stamp, c * dx + s * dy, -s * dx + c * dy, wrap_angle(to.yaw - from.yaw)};
}

std::string format_tum(const std::vector<Pose2>& poses) {
  std::string text = "# stamp x y z qx qy qz qw\n";
  char line[160];
  for (const Pose2& p : poses) {
    std::snprintf(line, sizeof line, "%.6f %.6f %.6f 0 0 0 %.9f %.9f\n", p.stamp, p.x, p.y,
                  std::sin(p.yaw / 2.0), std::cos(p.yaw / 2.0));
    text += line;
  }
  return text;
}

void write_tum(const std::filesystem::path& file, const std::vector<Pose2>& poses) {
  io::AtomicFile out(file);
  out.write(format_tum(poses));
  out.commit();
}

std::vector<Pose2> parse_tum(const std::string& text, const std::string& name) {
  std::vector<Pose2> poses;
  std::istringstream in(text);
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = name + ":" + std::to_string(number) + ": ";
    double v[8];
    parse_tum_line(std::string_view(line).substr(first), where, v);
    const double qx = v[4], qy = v[5], qz = v[6], qw = v[7];
    const double norm = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
    if (std::abs(norm - 1.0) > 1e-3) {
      throw InputError(where + "expected a unit quaternion qx qy qz qw, found one of norm " +
                       std::to_string(norm));
    }
    if (!poses.empty() && v[0] <= poses.back().stamp) {
      throw InputError(where + "expected a stamp after " + std::to_string(poses.back().stamp) +
                       ", found " + std::to_string(v[0]));
    }
    const double yaw = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
    poses.push_back({v[0], v[1], v[2], yaw});
  }
  if (poses.empty())
    throw InputError(name + ": expected TUM poses 'stamp x y z qx qy qz qw', found none");
  return poses;
}

std::vector<Pose2> read_tum(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open the trajectory");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_tum(text.str(), file.string());
}

std::vector<VehicleSample> read_vehicle_csv(const std::filesystem::path& file) {
  io::CsvReader csv(file);
  const int c_stamp = csv.require("stamp"), c_x = csv.require("x"), c_y = csv.require("y");
  const int c_yaw = csv.require("yaw"), c_v = csv.require("v"), c_w = csv.require("yaw_rate");
  std::vector<VehicleSample> samples;
  while (csv.next_row()) {
    VehicleSample s;
    s.pose = {csv.finite_number(c_stamp), csv.finite_number(c_x), csv.finite_number(c_y),
              csv.finite_number(c_yaw)};
    require_increasing(csv, samples.empty() ? 0.0 : samples.back().pose.stamp, s.pose.stamp,
                       samples.empty());
    s.speed = csv.finite_number(c_v);
    s.yaw_rate = csv.finite_number(c_w);
    samples.push_back(s);
  }
  if (samples.size() < 2)
    throw InputError(file.string() + ": expected at least 2 rows, found " +
                     std::to_string(samples.size()));
  return samples;
}

std::vector<GyroSample> read_gyro_csv(const std::filesystem::path& file) {
  io::CsvReader csv(file);
  const int c_stamp = csv.require("stamp"), c_gyro = csv.require("gyro_z");
  std::vector<GyroSample> samples;
  while (csv.next_row()) {
    const GyroSample s{csv.finite_number(c_stamp), csv.finite_number(c_gyro)};
    require_increasing(csv, samples.empty() ? 0.0 : samples.back().stamp, s.stamp, samples.empty());
    samples.push_back(s);
  }
  if (samples.size() < 2)
    throw InputError(file.string() + ": expected at least 2 rows, found " +
                     std::to_string(samples.size()));
  return samples;
}

}  // namespace rave::motion
