#include "rave/motion/rig_model.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cassert>

#include "rave/motion/kinematics.hpp"

namespace rave::motion {

namespace {

constexpr int kPlanarIndices[3] = {0, 1, 5};
constexpr int kFullIndices[6] = {0, 1, 2, 3, 4, 5};

}  // namespace

BodyAxes rig_axes(const Rig& rig, std::span<const std::vector<Scan>> scans) {
  for (const RadarMount& mount : rig.radars) {
    if (!mount.planar()) return BodyAxes::full;
  }
  for (const std::vector<Scan>& radar : scans) {
    for (const Scan& scan : radar) {
      if (std::any_of(scan.z.begin(), scan.z.end(), [](double z) { return z != 0.0; })) {
        return BodyAxes::full;
      }
    }
  }
  return BodyAxes::planar;
}

std::span<const int> body_axes_indices(BodyAxes axes) {
  if (axes == BodyAxes::planar) return kPlanarIndices;
  return kFullIndices;
}

bool is_angular_unknown(BodyAxes axes, int k) {
  return body_axes_indices(axes)[std::size_t(k)] >= 3;
}

void RigModel::clear() {
  rows_.clear();
  measurements_.clear();
  radar_.clear();
  detections_.clear();
  every_scan_has_snr_ = true;
}

void RigModel::add_scan(const RadarMount& mount, uint32_t radar, const Scan& scan, double offset,
                        const Solution& rate) {
  const int n = unknowns();
  assert(rate.size() == 0 || rate.size() == n);
  every_scan_has_snr_ = every_scan_has_snr_ && scan.has_snr();
  if (!every_scan_has_snr_) detections_.snr.clear();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const Eigen::Vector3d p(scan.x[i], scan.y[i], scan.z[i]);
    if (!(p.squaredNorm() > 0.0)) continue;
    double b = scan.doppler[i];
    const auto append = [&](const auto& doppler_coefficients) {
      for (int k = 0; k < n; ++k) {
        const double a = -doppler_coefficients(k);
        rows_.push_back(a);
        if (rate.size() == n) b += offset * a * rate(k);
      }
    };
    if (axes_ == BodyAxes::planar) {
      append(planar_doppler_row(mount, p.head<2>()));
    } else {
      append(doppler_row(mount, p));
    }
    measurements_.push_back(b);
    radar_.push_back(radar);
    const Eigen::Vector3d in_car = mount.translation + mount.rotation * p;
    detections_.x.push_back(in_car.x());
    detections_.y.push_back(in_car.y());
    detections_.z.push_back(in_car.z());
    detections_.doppler.push_back(scan.doppler[i]);
    if (every_scan_has_snr_) detections_.snr.push_back(scan.snr[i]);
  }
}

LinearModelView RigModel::view() const {
  LinearModelView view;
  view.unknowns = unknowns();
  view.rows = BorrowedArray<double>(rows_);
  view.measurements = BorrowedArray<double>(measurements_);
  return view;
}

std::span<const double> RigModel::row(std::size_t i) const {
  const auto n = static_cast<std::size_t>(unknowns());
  return std::span<const double>(rows_).subspan(i * n, n);
}

}  // namespace rave::motion
