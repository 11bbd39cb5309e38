#include "messages.hpp"

#include <cmath>
#include <cstring>

namespace rave::ros_node {

namespace {
// Row-major 6x6 (x, y, z, rot x, rot y, rot z): one 3x3 block at (offset, offset).
void put_block(boost::array<double, 36>& out, int offset, const Eigen::Matrix3d& block) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const double v = block(r, c);
      const bool unknown =
          !std::isfinite(block(r, r)) || !std::isfinite(block(c, c)) || !std::isfinite(v);
      out[static_cast<std::size_t>(6 * (offset + r) + offset + c)] =
          unknown ? (r == c ? kUnknownVariance : 0.0) : v;
    }
  }
}
}  // namespace

geometry_msgs::TwistWithCovarianceStamped twist_message(
    const std_msgs::Header& header, const Eigen::Vector3d& linear,
    const Eigen::Matrix3d& covariance, const std::optional<Eigen::Vector3d>& angular,
    const std::optional<Eigen::Matrix3d>& angular_covariance) {
  geometry_msgs::TwistWithCovarianceStamped msg;
  msg.header = header;
  msg.twist.twist.linear.x = linear.x();
  msg.twist.twist.linear.y = linear.y();
  msg.twist.twist.linear.z = linear.z();
  msg.twist.covariance.fill(0.0);
  put_block(msg.twist.covariance, 0, covariance);
  if (angular) {
    msg.twist.twist.angular.x = angular->x();
    msg.twist.twist.angular.y = angular->y();
    msg.twist.twist.angular.z = angular->z();
  }
  put_block(msg.twist.covariance, 3,
            angular_covariance ? *angular_covariance : Eigen::Matrix3d::Constant(NAN));
  return msg;
}

sensor_msgs::PointField float32_field(const std::string& name, uint32_t offset) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = sensor_msgs::PointField::FLOAT32;
  f.count = 1;
  return f;
}

sensor_msgs::PointCloud2 detections_cloud(const std_msgs::Header& header, const Scan& scan,
                                          const std::vector<uint8_t>& mask, uint8_t keep) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header = header;
  const char* names[] = {"x", "y", "z", "doppler"};
  for (uint32_t k = 0; k < 4; ++k) cloud.fields.push_back(float32_field(names[k], 4 * k));
  cloud.point_step = 16;
  cloud.height = 1;
  cloud.is_dense = true;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if ((mask[i] != 0 ? 1 : 0) != keep) continue;
    const float values[] = {static_cast<float>(scan.x[i]), static_cast<float>(scan.y[i]),
                            static_cast<float>(scan.z[i]), static_cast<float>(scan.doppler[i])};
    const std::size_t at = cloud.data.size();
    cloud.data.resize(at + sizeof values);
    std::memcpy(cloud.data.data() + at, values, sizeof values);
  }
  cloud.width = static_cast<uint32_t>(cloud.data.size() / cloud.point_step);
  cloud.row_step = static_cast<uint32_t>(cloud.data.size());
  return cloud;
}

}  // namespace rave::ros_node
