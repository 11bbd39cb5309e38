// The PointCloud2 decoder (rave/io/pointcloud2.hpp). C++17: see bag_source.cpp.
#include "rave/io/pointcloud2.hpp"

#include <cmath>
#include <cstring>

namespace rave::io {

namespace {

uint32_t datatype_size(uint8_t datatype) {
  switch (datatype) {
    case sensor_msgs::PointField::INT8:
    case sensor_msgs::PointField::UINT8:
      return 1;
    case sensor_msgs::PointField::INT16:
    case sensor_msgs::PointField::UINT16:
      return 2;
    case sensor_msgs::PointField::INT32:
    case sensor_msgs::PointField::UINT32:
    case sensor_msgs::PointField::FLOAT32:
      return 4;
    case sensor_msgs::PointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

// The byte counts a cloud must hold. Single-row clouds are not addressed through row_step.
void check_extent(const sensor_msgs::PointCloud2& cloud) {
  const std::size_t points = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (cloud.data.size() < points * cloud.point_step && cloud.height <= 1) {
    throw CloudLayoutError(CloudDefect::short_data,
                           "expected " + std::to_string(points * cloud.point_step) +
                               " bytes of point data (width x height x point_step), found " +
                               std::to_string(cloud.data.size()));
  }
  const std::size_t row_bytes = static_cast<std::size_t>(cloud.width) * cloud.point_step;
  if (cloud.height > 1 && cloud.row_step < row_bytes) {
    throw CloudLayoutError(
        CloudDefect::bad_row_step,
        "expected row_step >= width x point_step = " + std::to_string(row_bytes) +
            " (rows that do not overlap), found " + std::to_string(cloud.row_step));
  }
  const std::size_t rows_bytes = static_cast<std::size_t>(cloud.row_step) * cloud.height;
  if (cloud.height > 1 && cloud.data.size() < rows_bytes) {
    throw CloudLayoutError(CloudDefect::short_data,
                           "expected " + std::to_string(rows_bytes) +
                               " bytes of point data (row_step x height), found " +
                               std::to_string(cloud.data.size()));
  }
}

}  // namespace

std::string cloud_field_names(const sensor_msgs::PointCloud2& cloud) {
  std::string names;
  for (const auto& f : cloud.fields) names += (names.empty() ? "" : ",") + f.name;
  return names;
}

CloudFieldMap field_map(const BagFieldPreset& preset) {
  CloudFieldMap map;
  map.doppler = preset.doppler;
  map.snr = preset.snr;
  map.origin = "the preset '" + preset.name + "'";
  return map;
}

const char* defect_name(CloudDefect defect) {
  switch (defect) {
    case CloudDefect::big_endian:
      return "big_endian";
    case CloudDefect::short_data:
      return "short_data";
    case CloudDefect::bad_row_step:
      return "bad_row_step";
    case CloudDefect::missing_field:
      return "missing_field";
    case CloudDefect::bad_field:
      return "bad_field";
  }
  return "bad_field";
}

double CloudDecoder::Field::read(const uint8_t* point) const {
  const uint8_t* p = point + offset;
  switch (datatype) {
    case sensor_msgs::PointField::INT8: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case sensor_msgs::PointField::UINT8:
      return *p;
    case sensor_msgs::PointField::INT16: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case sensor_msgs::PointField::UINT16: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case sensor_msgs::PointField::INT32: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case sensor_msgs::PointField::UINT32: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case sensor_msgs::PointField::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
  }
}

CloudDecoder::Field CloudDecoder::field(const std::string& name,
                                        const CloudFieldMap& fields) const {
  for (const auto& f : cloud_.fields) {
    if (f.name != name) continue;
    const uint32_t size = datatype_size(f.datatype);
    if (size == 0 || static_cast<uint64_t>(f.offset) + size > cloud_.point_step) {
      throw CloudLayoutError(
          CloudDefect::bad_field,
          "field '" + name + "': expected a numeric PointField inside point_step " +
              std::to_string(cloud_.point_step) + ", found datatype " + std::to_string(f.datatype) +
              " at offset " + std::to_string(f.offset));
    }
    return {f.offset, f.datatype};
  }
  throw CloudLayoutError(CloudDefect::missing_field, "expected the field '" + name + "' of " +
                                                         fields.origin + ", found fields " +
                                                         cloud_field_names(cloud_));
}

CloudDecoder::CloudDecoder(const sensor_msgs::PointCloud2& cloud, const CloudFieldMap& fields)
    : cloud_(cloud), has_snr_(!fields.snr.empty()), negate_doppler_(fields.negate_doppler) {
  if (cloud.is_bigendian) {
    throw CloudLayoutError(CloudDefect::big_endian,
                           "expected a little-endian PointCloud2, found is_bigendian = true");
  }
  check_extent(cloud);
  x_ = field(fields.x, fields);
  y_ = field(fields.y, fields);
  z_ = field(fields.z, fields);
  doppler_ = field(fields.doppler, fields);
  if (has_snr_) snr_ = field(fields.snr, fields);
}

SkippedPoints CloudDecoder::decode(Scan& scan) const {
  SkippedPoints skipped;
  const std::size_t points = static_cast<std::size_t>(cloud_.width) * cloud_.height;
  scan.reserve(scan.size() + points);
  if (has_snr_) scan.snr.reserve(scan.snr.size() + points);
  for (uint32_t row = 0; row < cloud_.height; ++row) {
    for (uint32_t column = 0; column < cloud_.width; ++column) {
      const uint8_t* point = cloud_.data.data() + static_cast<std::size_t>(row) * cloud_.row_step +
                             static_cast<std::size_t>(column) * cloud_.point_step;
      const double x = x_.read(point), y = y_.read(point), z = z_.read(point);
      const double doppler = doppler_.read(point), snr = has_snr_ ? snr_.read(point) : 0.0;
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(doppler) ||
          !std::isfinite(snr)) {
        ++skipped.non_finite;
        continue;
      }
      if (x == 0.0 && y == 0.0 && z == 0.0) {
        ++skipped.at_origin;
        continue;
      }
      scan.x.push_back(x);
      scan.y.push_back(y);
      scan.z.push_back(z);
      scan.doppler.push_back(negate_doppler_ ? -doppler : doppler);
      if (has_snr_) scan.snr.push_back(snr);
    }
  }
  return skipped;
}

}  // namespace rave::io
