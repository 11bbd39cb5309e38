// rave/io/scan_source.hpp - where scans come from: one interface for every data format.
//
// A ScanSource yields the scans of one sequence in time order, with ground truth when the format
// carries it. open_source() picks the reader from the path:
//   - a `.csv` file (the canonical format), or a folder holding `scans.csv`;
//   - a `.bag` file (ROS 1, sensor_msgs/PointCloud2; rave/io/bag_source.hpp), when rave was built
//     with RAVE_WITH_ROSBAG;
//   - a View-of-Delft / KITTI-style radar `.bin` file, or a folder of them
//     (rave/io/bin_source.hpp);
//   - `synthetic:NAME[:key=value,...]`, a named, seeded synthetic scenario
//     (rave/io/synthetic_source.hpp);
//   - `radarscenes:SEQUENCE_DIR:radarN` and `nuscenes:DATAROOT:SCENE:RADAR_FRONT`, one radar of
//     the data sets as distributed (rave/io/radarscenes.hpp, rave/io/nuscenes.hpp).
// Readers for further formats register in the table in scan_source.cpp; every `rave` subcommand
// that reads scans goes through open_source(). A sequence without a single scan (a header-only
// CSV, a bag topic without messages, every row dropped by skip_bad_rows) is refused: the first
// next() throws InputError naming the source, with its notes.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rave/scan.hpp"

namespace rave::io {

// SourceOptions::truth_topic that reads no truth topic at all.
inline constexpr const char* kNoTruthTopic = "none";

struct SourceOptions {
  // Drop detections with a bad number, NaN/Inf or a stamp that goes backwards, instead of
  // stopping with an error; the count is reported in ScanSource::notes().
  bool skip_bad_rows = false;
  // Ground truth file; when empty, a reader looks for the format's usual companion file
  // (truth.csv beside scans.csv).
  std::filesystem::path truth;
  // For message-based formats (bags): the topic with the radar scans and a field preset name.
  std::string topic;
  std::string fields;

  // Ground truth from a topic of the same bag: geometry_msgs/TwistStamped,
  // geometry_msgs/TwistWithCovarianceStamped, nav_msgs/Odometry (its twist, in the child frame)
  // or geometry_msgs/PoseStamped (the body's pose in a world frame; differentiated by central
  // differences). Twists are taken as the body frame's linear velocity v_b and angular velocity
  // w_b, expressed in the body frame. Empty: `truth` when it names a CSV, else the bag's only
  // topic of one of those types, if it has exactly one (named in notes()); kNoTruthTopic: none.
  std::string truth_topic;
  // The radar's mounting in that body frame (extrinsics): its origin p_br [m] and the rotation
  // R_br taking radar-frame vectors to body-frame vectors. The radar's velocity, in the radar
  // frame, is then v_r = R_br^T (v_b + w_b x p_br) (the lever arm). Identity: radar = body.
  Eigen::Vector3d radar_translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond radar_rotation = Eigen::Quaterniond::Identity();
};

class ScanSource {
 public:
  virtual ~ScanSource() = default;
  // Fills `scan` with the next scan; false after the last one. Throws InputError on bad data.
  virtual bool next(Scan& scan) = 0;
  // Ground truth of the sequence, or nullptr when there is none.
  virtual const std::vector<TruthSample>* truth() const { return nullptr; }
  // Things the user should know (rows skipped, fallbacks taken), filled as reading goes.
  virtual std::vector<std::string> notes() const { return {}; }
  // The path or name of the sequence, for messages and result tables.
  virtual std::string name() const = 0;
};

// A source that reads its whole sequence when it is opened (the recorded files are a few MB):
// the CSV, bag and .bin readers fill scans_, truth_ (empty = no truth), notes_ in their
// constructors and inherit the rest.
class InMemoryScanSource : public ScanSource {
 public:
  bool next(Scan& scan) override {
    if (cursor_ >= scans_.size()) return false;
    scan = std::move(scans_[cursor_++]);
    return true;
  }
  const std::vector<TruthSample>* truth() const override {
    return truth_.empty() ? nullptr : &truth_;
  }
  std::vector<std::string> notes() const override { return notes_; }
  std::string name() const override { return name_; }

 protected:
  explicit InMemoryScanSource(std::string name) : name_(std::move(name)) {}

  std::string name_;
  std::vector<Scan> scans_;
  std::vector<TruthSample> truth_;
  std::vector<std::string> notes_;

 private:
  std::size_t cursor_ = 0;
};

std::unique_ptr<ScanSource> open_source(const std::filesystem::path& path,
                                        const SourceOptions& options = {});

// Reads every scan of a source (a convenience for tools that need random access).
std::vector<Scan> read_all(ScanSource& source);

// The canonical CSV (header `stamp,x,y,z,doppler` plus optional `snr`, `rcs`, `label`, in any
// order; unknown columns are ignored). Rows of one scan share one stamp. Parsed eagerly.
std::unique_ptr<ScanSource> open_scans_csv(const std::filesystem::path& file,
                                           const SourceOptions& options);

// `stamp,vx,vy[,vz]`, stamps strictly increasing.
std::vector<TruthSample> read_truth_csv(const std::filesystem::path& file);
// The same format (with vz), 6 decimals: what read_truth_csv and `rave eval --truth` read.
std::string format_truth_csv(const std::vector<TruthSample>& truth);

}  // namespace rave::io
