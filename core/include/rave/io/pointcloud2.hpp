// rave/io/pointcloud2.hpp - radar detections out of a sensor_msgs/PointCloud2: the one decoder
// of the bag reader (bag_source.cpp) and the live node (core/ros/).
//
// A CloudFieldMap names the fields holding x, y, z, the Doppler and the SNR (a bag field preset,
// or the node's ~field_* parameters). CloudDecoder checks one message's layout against it
// (little-endian, numeric fields inside point_step, rows that do not overlap, enough bytes) and
// throws a CloudLayoutError naming what is wrong; decode() then appends its points to a Scan,
// skipping (and counting) points with a non-finite value and points at the origin (no
// direction). Messages carry no location: the caller prefixes the file or topic and message.
//
// C++17 and ROS headers (cmake/FindRosbag.cmake): include it only from the C++17 libraries.
#pragma once

#include <sensor_msgs/PointCloud2.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "rave/error.hpp"
#include "rave/io/bag_source.hpp"
#include "rave/scan.hpp"

namespace rave::io {

struct CloudFieldMap {
  std::string x = "x", y = "y", z = "z";
  std::string doppler;          // range rate, m/s
  std::string snr;              // fed to the SNR gate; empty: the scan has no SNR
  bool negate_doppler = false;  // the field holds the range rate with the opposite sign
  std::string origin;           // where the names come from, for messages: "the preset 'irs'"
};

CloudFieldMap field_map(const BagFieldPreset& preset);

// "x,y,z,intensity,velocity": the cloud's field names, for messages.
std::string cloud_field_names(const sensor_msgs::PointCloud2& cloud);

// What is wrong with a cloud's layout (the node counts them by kind).
enum class CloudDefect : uint8_t { big_endian, short_data, bad_row_step, missing_field, bad_field };
inline constexpr std::size_t kCloudDefects = 5;
const char* defect_name(CloudDefect defect);

class CloudLayoutError : public InputError {
 public:
  CloudLayoutError(CloudDefect defect, const std::string& message)
      : InputError(message), defect_(defect) {}
  CloudDefect defect() const { return defect_; }

 private:
  CloudDefect defect_;
};

// Points decode() left out.
struct SkippedPoints {
  std::size_t non_finite = 0;  // a NaN or infinite coordinate, Doppler or SNR
  std::size_t at_origin = 0;   // x = y = z = 0
  std::size_t total() const { return non_finite + at_origin; }
};

class CloudDecoder {
 public:
  // Checks the layout; throws CloudLayoutError. Keeps a reference to `cloud`.
  CloudDecoder(const sensor_msgs::PointCloud2& cloud, const CloudFieldMap& fields);

  // Appends the cloud's usable points to scan's x, y, z, doppler (and snr when mapped); the
  // stamp and labels are left alone.
  SkippedPoints decode(Scan& scan) const;

 private:
  struct Field {
    uint32_t offset = 0;
    uint8_t datatype = 0;
    double read(const uint8_t* point) const;
  };
  Field field(const std::string& name, const CloudFieldMap& fields) const;

  const sensor_msgs::PointCloud2& cloud_;
  Field x_, y_, z_, doppler_, snr_;
  bool has_snr_ = false;
  bool negate_doppler_ = false;
};

}  // namespace rave::io
