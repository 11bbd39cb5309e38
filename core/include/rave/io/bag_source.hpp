// rave/io/bag_source.hpp - radar scans from ROS 1 bags (sensor_msgs/PointCloud2), and ground
// truth from a twist, odometry or pose topic of the same bag.
//
// One PointCloud2 message is one scan. Its fields are mapped by a preset (SourceOptions::fields,
// `--fields`); with no preset, the first preset whose field names all appear in the first
// message is taken (and named in notes()):
//
//   preset     fields in the message                     doppler         snr (gate input)
//   irs        x,y,z,snr_db,noise_db,v_doppler_mps       v_doppler_mps   snr_db
//   coloradar  x,y,z,intensity,range,doppler             doppler         intensity
//   ti_mmwave  x,y,z,intensity,velocity                  velocity        intensity
//
// Each field may be any PointField numeric type; big-endian clouds are refused. Points with a
// non-finite coordinate or Doppler, or at the origin (no direction), are dropped (a PointCloud2
// with is_dense = false is allowed to hold them) and counted in notes().
// Stamps: the message's header stamp; when it is 0 (some drivers never set it), the bag's record
// time, and notes() says so. Scans must come in time order (else InputError, or dropped with
// skip_bad_rows).
//
// The topic (SourceOptions::topic, `--topic`) may be left empty when the bag has exactly one
// PointCloud2 topic. Ground truth: SourceOptions::truth_topic (see there), converted into the
// radar frame with the extrinsics and linearly interpolated at each scan's stamp (scans outside
// the truth's time span get no truth row); or SourceOptions::truth, a truth CSV.
//
// Format 2.0 only, unencrypted. The file's structure is checked before librosbag reads it
// (core/src/io/bag_check.hpp): a damaged or truncated bag is an InputError naming the byte.
//
// Built only with RAVE_WITH_ROSBAG (Debian: librosbag-storage-dev libsensor-msgs-dev
// libgeometry-msgs-dev libnav-msgs-dev). This header compiles as C++17 because the ROS message
// headers cannot be compiled as C++20 (see cmake/FindRosbag.cmake).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "rave/io/scan_source.hpp"

namespace rave::io {

struct BagFieldPreset {
  std::string name;
  std::vector<std::string> fields;  // every field the message must carry
  std::string doppler;              // the field holding the Doppler (range rate, m/s)
  std::string snr;                  // the field fed to the SNR gate
};

const std::vector<BagFieldPreset>& bag_field_presets();

std::unique_ptr<ScanSource> open_bag(const std::filesystem::path& file,
                                     const SourceOptions& options);

// The body frame's motion at one instant, expressed in the body frame.
struct BodyTwist {
  double stamp = 0.0;
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   // v_b [m/s]
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();  // w_b [rad/s]
};

// The body's pose in a world frame: p_wb and R_wb (body-frame vectors to world-frame vectors).
struct BodyPose {
  double stamp = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// Velocities from poses by central differences (one-sided at the two ends), expressed in the
// body frame: v_b(k) = R_wb(k)^T (p(k+1) - p(k-1)) / (t(k+1) - t(k-1)) and
// w_b(k) = log(R_wb(k-1)^T R_wb(k+1)) / (t(k+1) - t(k-1)). Needs two poses with increasing stamps;
// `what` names the topic in the InputError otherwise.
std::vector<BodyTwist> twists_from_poses(const std::vector<BodyPose>& poses,
                                         const std::string& what);

// The radar's velocity in the radar frame at each of `stamps` (that lies inside the twists' time
// span), with the lever arm: v_r = R_br^T (v_b + w_b x p_br), linearly interpolated in time.
std::vector<TruthSample> radar_truth_at(const std::vector<BodyTwist>& twists,
                                        const SourceOptions& extrinsics,
                                        const std::vector<double>& stamps);

}  // namespace rave::io
