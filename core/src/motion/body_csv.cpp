#include "rave/motion/body_csv.hpp"

#include <cmath>
#include <cstdio>

#include "rave/io/atomic_file.hpp"
#include "rave/io/csv.hpp"

namespace rave::motion {

namespace {

constexpr const char* kAxes[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};

bool observable(const BodyEstimate& e, int axis) { return !e.planar || axis < 2 || axis == 5; }

std::string covariance_column(int row, int col) {
  return std::string("cov_") + kAxes[row] + "_" + kAxes[col];
}

void append(std::string& line, const char* format, double value) {
  if (std::isfinite(value)) {
    char buffer[48];
    std::snprintf(buffer, sizeof buffer, format, value);
    line += buffer;
  }
  line += ',';
}

BodyStatus parse_status(const io::CsvReader& csv, std::string_view text) {
  if (text == "ok") return BodyStatus::ok;
  if (text == "predicted") return BodyStatus::predicted;
  if (text == "failed") return BodyStatus::failed;
  throw InputError(csv.where() + "column 'status': expected ok, predicted or failed, found '" +
                   std::string(text) + "'");
}

}  // namespace

const char* body_status_name(BodyStatus status) {
  switch (status) {
    case BodyStatus::ok:
      return "ok";
    case BodyStatus::predicted:
      return "predicted";
    default:
      return "failed";
  }
}

BodyEstimate planar_body_estimate(double stamp, BodyStatus status, const Eigen::Vector3d& motion,
                                  const Eigen::Matrix3d& covariance) {
  BodyEstimate e;
  e.stamp = stamp;
  e.status = status;
  e.planar = true;
  e.motion.linear = {motion(0), motion(1), 0.0};
  e.motion.angular = {0.0, 0.0, motion(2)};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) e.covariance(kPlanarAxes[r], kPlanarAxes[c]) = covariance(r, c);
  }
  return e;
}

Eigen::Vector3d planar_motion(const BodyEstimate& e) {
  return {e.motion.linear.x(), e.motion.linear.y(), e.motion.angular.z()};
}

std::string body_header() {
  std::string header = "stamp,vx,vy,vz,wx,wy,wz,status,radars,measurements";
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) header += "," + covariance_column(r, c);
  }
  return header + "\n";
}

std::string format_body(const BodyEstimate& e) {
  std::string line;
  line.reserve(256);
  append(line, "%.6f", e.stamp);
  Eigen::Matrix<double, 6, 1> motion;
  motion << e.motion.linear, e.motion.angular;
  for (int k = 0; k < 6; ++k) append(line, "%.6f", e.usable() ? motion(k) : NAN);
  line += body_status_name(e.status);
  line += ',' + std::to_string(e.radars) + ',' + std::to_string(e.measurements);
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) {
      line += ',';
      const double value = e.covariance(r, c);
      if (!e.usable() || !observable(e, r) || !observable(e, c) || !std::isfinite(value)) continue;
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, "%.6g", value);
      line += buffer;
    }
  }
  return line + '\n';
}

std::vector<BodyEstimate> read_body_csv(const std::filesystem::path& file) {
  io::CsvReader csv(file);
  // One radar's estimates (rave estimate without --rig) have vx, vy, vz but no angular rate.
  if (csv.column("wz") < 0 && csv.column("vx") >= 0 && csv.column("inliers") >= 0) {
    throw InputError(file.string() +
                     ":1: expected body motion (rave estimate --rig: vx ... wz), found one "
                     "radar's estimates (no wz): rave eval scores those with --truth, rave "
                     "odometry takes them with --radar-estimates FILE --rig RIG.toml --radar NAME");
  }
  const int c_stamp = csv.require("stamp");
  int c_motion[6];
  for (int k = 0; k < 6; ++k) c_motion[k] = csv.require(kAxes[k]);
  const int c_status = csv.require("status");
  const int c_radars = csv.column("radars");
  const int c_measurements = csv.column("measurements");
  int c_cov[6][6];
  for (int r = 0; r < 6; ++r) {
    for (int c = r; c < 6; ++c) c_cov[r][c] = c_cov[c][r] = csv.column(covariance_column(r, c));
  }
  std::vector<BodyEstimate> rows;
  while (csv.next_row()) {
    BodyEstimate e;
    e.stamp = csv.finite_number(c_stamp);
    if (!rows.empty() && e.stamp <= rows.back().stamp) {
      throw InputError(csv.where() + "column 'stamp': expected a stamp after " +
                       std::to_string(rows.back().stamp) + ", found " +
                       std::string(csv.field(c_stamp)));
    }
    e.status = parse_status(csv, csv.field(c_status));
    if (c_radars >= 0) e.radars = static_cast<uint32_t>(csv.integer(c_radars));
    if (c_measurements >= 0) e.measurements = static_cast<uint32_t>(csv.integer(c_measurements));
    if (e.usable()) {
      for (int k = 0; k < 3; ++k) e.motion.linear(k) = csv.finite_number(c_motion[k]);
      for (int k = 0; k < 3; ++k) e.motion.angular(k) = csv.finite_number(c_motion[3 + k]);
      // 3-D when the vz variance is given.
      e.planar = c_cov[2][2] < 0 || csv.field(c_cov[2][2]).empty();
      for (int r = 0; r < 6; ++r) {
        for (int c = 0; c < 6; ++c) {
          if (c_cov[r][c] >= 0 && !csv.field(c_cov[r][c]).empty()) {
            e.covariance(r, c) = csv.finite_number(c_cov[r][c]);
          }
        }
      }
    }
    rows.push_back(e);
  }
  return rows;
}

void write_body_csv(const std::filesystem::path& file, const std::vector<BodyEstimate>& estimates) {
  io::AtomicFile out(file);
  out.write(body_header());
  for (const BodyEstimate& e : estimates) out.write(format_body(e));
  out.commit();
}

}  // namespace rave::motion
