// The ROS 1 bag reader (rave/io/bag_source.hpp).
//
// Compiled as C++17 in its own library (core/core.cmake): the generated ROS 1 message headers use
// std::allocator<void>::rebind, which C++20 removed. Keep this file free of C++20.
#include "rave/io/bag_source.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/TwistWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <set>

#include "bag_check.hpp"
#include "rave/error.hpp"
#include "rave/io/pointcloud2.hpp"

namespace rave::io {

const std::vector<BagFieldPreset>& bag_field_presets() {
  static const std::vector<BagFieldPreset> presets = {
      {"irs", {"x", "y", "z", "snr_db", "noise_db", "v_doppler_mps"}, "v_doppler_mps", "snr_db"},
      {"coloradar", {"x", "y", "z", "intensity", "range", "doppler"}, "doppler", "intensity"},
      {"ti_mmwave", {"x", "y", "z", "intensity", "velocity"}, "velocity", "intensity"},
  };
  return presets;
}

namespace {

std::string preset_names() {
  std::string names;
  for (const auto& p : bag_field_presets()) names += (names.empty() ? "" : ", ") + p.name;
  return names;
}

// The message types read_truth_topic understands.
constexpr const char* kTruthTypes[] = {"geometry_msgs/TwistStamped",
                                       "geometry_msgs/TwistWithCovarianceStamped",
                                       "nav_msgs/Odometry", "geometry_msgs/PoseStamped"};

std::string topics_of_type(const rosbag::Bag& bag, const std::string& datatype) {
  rosbag::View all(bag);
  std::set<std::string> topics;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    if (datatype.empty() || c->datatype == datatype)
      topics.insert(c->topic + " (" + c->datatype + ")");
  }
  std::string list;
  for (const auto& t : topics) list += (list.empty() ? "" : ", ") + t;
  return list.empty() ? "none" : list;
}

// The datatype of a topic, or "" when the bag has no such topic.
std::string topic_datatype(const rosbag::Bag& bag, const std::string& topic) {
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  for (const rosbag::ConnectionInfo* c : view.getConnections()) return c->datatype;
  return "";
}

double stamp_or_record_time(const ros::Time& header, const rosbag::MessageInstance& m,
                            bool& fell_back) {
  if (header.isZero()) {
    fell_back = true;
    return m.getTime().toSec();
  }
  return header.toSec();
}

// A truth topic's messages must be finite: a NaN would turn into NaN errors in every score
// (refused, as in a truth CSV).
void check_truth_finite(const std::string& where, const std::vector<BodyPose>& poses,
                        const std::vector<BodyTwist>& twists) {
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (!poses[k].position.allFinite() || !poses[k].orientation.coeffs().allFinite()) {
      throw InputError(where + ": message " + std::to_string(k) + " (stamp " +
                       std::to_string(poses[k].stamp) +
                       "): expected a finite pose, found NaN or Inf");
    }
  }
  for (std::size_t k = 0; k < twists.size(); ++k) {
    if (!twists[k].linear.allFinite() || !twists[k].angular.allFinite()) {
      throw InputError(where + ": message " + std::to_string(k) + " (stamp " +
                       std::to_string(twists[k].stamp) +
                       "): expected a finite twist, found NaN or Inf");
    }
  }
}

// The truth's twists (from the topic's twists or its poses): some, in strictly increasing time.
void check_truth_twists(const std::string& where, const std::vector<BodyTwist>& twists) {
  if (twists.empty()) throw InputError(where + ": expected messages, found none");
  for (std::size_t k = 1; k < twists.size(); ++k) {
    if (!(twists[k].stamp > twists[k - 1].stamp)) {
      throw InputError(where + ": expected strictly increasing stamps, found " +
                       std::to_string(twists[k].stamp) + " after " +
                       std::to_string(twists[k - 1].stamp));
    }
  }
}

class BagScanSource final : public InMemoryScanSource {
 public:
  BagScanSource(const std::filesystem::path& file, const SourceOptions& options)
      : InMemoryScanSource(file.string()) {
    // librosbag reads a damaged bag past its buffers instead of throwing: check it first.
    check_bag_structure(file);
    rosbag::Bag bag;
    try {
      bag.open(file.string(), rosbag::bagmode::Read);
    } catch (const rosbag::BagException& e) {
      throw InputError(name_ +
                       ": expected a ROS 1 bag (format 2.0), could not open it: " + e.what());
    }
    try {
      topic_ = choose_topic(bag, options.topic);
      read_scans(bag, options);
      // A named truth topic, else a truth CSV, else (unless told "none") the only truth topic.
      const bool named = !options.truth_topic.empty() && options.truth_topic != kNoTruthTopic;
      if (named) {
        read_truth_topic(bag, options, options.truth_topic);
      } else if (!options.truth.empty()) {
        truth_ = read_truth_csv(options.truth);
      } else if (options.truth_topic.empty()) {
        if (const std::string only = only_truth_topic(bag); !only.empty()) {
          read_truth_topic(bag, options, only);
        }
      }
    } catch (const rosbag::BagException& e) {
      throw InputError(name_ + ": reading the bag failed: " + e.what());
    } catch (const ros::Exception& e) {
      throw InputError(name_ + ": a message could not be decoded: " + e.what());
    } catch (const InputError&) {
      throw;
    } catch (const std::runtime_error& e) {
      // Thrown by rosbag's dependencies (ros::Time on an out-of-range time, pluginlib).
      throw InputError(name_ + ": reading the bag failed: " + e.what());
    }
  }

 private:
  std::string choose_topic(const rosbag::Bag& bag, const std::string& requested) {
    const std::string pointcloud = "sensor_msgs/PointCloud2";
    if (!requested.empty()) {
      const std::string datatype = topic_datatype(bag, requested);
      if (datatype != pointcloud) {
        throw InputError(name_ + ": topic '" + requested + "': expected a " + pointcloud +
                         " topic, found " + (datatype.empty() ? "no such topic" : datatype) +
                         "; PointCloud2 topics in the bag: " + topics_of_type(bag, pointcloud));
      }
      return requested;
    }
    rosbag::View all(bag);
    std::set<std::string> candidates;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      if (c->datatype == pointcloud) candidates.insert(c->topic);
    }
    if (candidates.size() != 1) {
      throw InputError(name_ + ": expected --topic (the bag has " +
                       std::to_string(candidates.size()) + " " + pointcloud +
                       " topics); topics in the bag: " + topics_of_type(bag, ""));
    }
    notes_.push_back(name_ + ": reading the only PointCloud2 topic, " + *candidates.begin());
    return *candidates.begin();
  }

  const BagFieldPreset& choose_preset(const sensor_msgs::PointCloud2& cloud,
                                      const std::string& requested) {
    if (!requested.empty()) {
      for (const auto& p : bag_field_presets()) {
        if (p.name == requested) return p;
      }
      throw InputError(name_ + ": --fields: expected one of " + preset_names() + ", found '" +
                       requested + "'");
    }
    for (const auto& p : bag_field_presets()) {
      const bool all = std::all_of(p.fields.begin(), p.fields.end(), [&](const std::string& name) {
        return std::any_of(cloud.fields.begin(), cloud.fields.end(),
                           [&](const sensor_msgs::PointField& f) { return f.name == name; });
      });
      if (all) {
        notes_.push_back(name_ + ": topic " + topic_ + ": fields " + cloud_field_names(cloud) +
                         " match the preset '" + p.name + "'");
        return p;
      }
    }
    throw InputError(name_ + ": topic " + topic_ + ": expected --fields (one of " + preset_names() +
                     "); no preset matches the message's fields " + cloud_field_names(cloud));
  }

  static CloudDecoder checked_decoder(const sensor_msgs::PointCloud2& cloud,
                                      const CloudFieldMap& fields, const std::string& where) {
    try {
      return CloudDecoder(cloud, fields);
    } catch (const CloudLayoutError& e) {
      throw InputError(where + ": " + e.what());
    }
  }

  void read_scans(const rosbag::Bag& bag, const SourceOptions& options) {
    rosbag::View view(bag, rosbag::TopicQuery(topic_));
    const BagFieldPreset* preset = nullptr;
    std::size_t message = 0, record_time_stamps = 0, dropped_points = 0, dropped_scans = 0;
    double last_stamp = -INFINITY;
    for (const rosbag::MessageInstance& m : view) {
      // Connections of this type only: check_bag_structure checked the lengths in their messages.
      if (m.getDataType() != "sensor_msgs/PointCloud2") continue;
      const auto cloud = m.instantiate<sensor_msgs::PointCloud2>();
      if (!cloud) continue;
      const std::string where =
          name_ + ": topic " + topic_ + ", message " + std::to_string(message);
      if (preset == nullptr) preset = &choose_preset(*cloud, options.fields);
      // The layout first (as before the decoder was shared): a broken message is an error even
      // when its stamp would drop it.
      const CloudDecoder decoder = checked_decoder(*cloud, field_map(*preset), where);
      bool fell_back = false;
      const double stamp = stamp_or_record_time(cloud->header.stamp, m, fell_back);
      if (fell_back) ++record_time_stamps;
      ++message;
      if (stamp < last_stamp) {
        if (!options.skip_bad_rows) {
          throw InputError(where + ": expected a stamp >= " + std::to_string(last_stamp) +
                           " (scans in time order), found " + std::to_string(stamp));
        }
        ++dropped_scans;
        continue;
      }
      last_stamp = stamp;
      Scan scan;
      scan.stamp = stamp;
      dropped_points += decoder.decode(scan).total();
      scans_.push_back(std::move(scan));
    }
    if (message == 0) {
      throw InputError(name_ + ": topic " + topic_ +
                       ": expected sensor_msgs/PointCloud2 messages, found none");
    }
    if (record_time_stamps > 0) {
      notes_.push_back(name_ + ": topic " + topic_ + ": " + std::to_string(record_time_stamps) +
                       " of " + std::to_string(message) +
                       " scans have header stamp 0; their stamp is the bag's record time");
    }
    if (dropped_points > 0) {
      notes_.push_back(name_ + ": topic " + topic_ + ": dropped " + std::to_string(dropped_points) +
                       " point(s) with a non-finite value or at the origin");
    }
    if (dropped_scans > 0) {
      notes_.push_back(name_ + ": topic " + topic_ + ": skipped " + std::to_string(dropped_scans) +
                       " scan(s) whose stamp goes backwards");
    }
  }

  // With neither a truth topic nor a truth CSV given: the bag's one topic of a ground-truth type,
  // named in notes(); "" (and a note listing them) when there are several, "" when none.
  std::string only_truth_topic(const rosbag::Bag& bag) {
    rosbag::View all(bag);
    std::map<std::string, std::string> candidates;  // topic -> its type
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      for (const char* type : kTruthTypes) {
        if (c->datatype == type) candidates.emplace(c->topic, c->datatype);
      }
    }
    std::string list;
    for (const auto& [topic, type] : candidates)
      list += (list.empty() ? "" : ", ") + topic + " (" + type + ")";
    if (candidates.size() > 1) {
      notes_.push_back(name_ + ": no ground truth read: several candidate truth topics (" + list +
                       "); choose one with --truth-topic / truth_topic");
      return "";
    }
    if (candidates.empty()) return "";
    notes_.push_back(name_ + ": ground truth from the only twist/odometry/pose topic, " + list +
                     " (--truth-topic none to ignore it)");
    return candidates.begin()->first;
  }

  void read_truth_topic(const rosbag::Bag& bag, const SourceOptions& options,
                        const std::string& topic) {
    const std::string datatype = topic_datatype(bag, topic);
    const std::string where = name_ + ": truth topic '" + topic + "'";
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    std::vector<BodyTwist> twists;
    std::vector<BodyPose> poses;
    bool fell_back = false;
    const auto twist_of = [](const geometry_msgs::Twist& t, double stamp) {
      BodyTwist b;
      b.stamp = stamp;
      b.linear = {t.linear.x, t.linear.y, t.linear.z};
      b.angular = {t.angular.x, t.angular.y, t.angular.z};
      return b;
    };
    for (const rosbag::MessageInstance& m : view) {
      if (datatype == "geometry_msgs/TwistStamped") {
        const auto msg = m.instantiate<geometry_msgs::TwistStamped>();
        if (msg)
          twists.push_back(
              twist_of(msg->twist, stamp_or_record_time(msg->header.stamp, m, fell_back)));
      } else if (datatype == "geometry_msgs/TwistWithCovarianceStamped") {
        const auto msg = m.instantiate<geometry_msgs::TwistWithCovarianceStamped>();
        if (msg)
          twists.push_back(
              twist_of(msg->twist.twist, stamp_or_record_time(msg->header.stamp, m, fell_back)));
      } else if (datatype == "nav_msgs/Odometry") {
        const auto msg = m.instantiate<nav_msgs::Odometry>();
        if (msg)
          twists.push_back(
              twist_of(msg->twist.twist, stamp_or_record_time(msg->header.stamp, m, fell_back)));
      } else if (datatype == "geometry_msgs/PoseStamped") {
        const auto msg = m.instantiate<geometry_msgs::PoseStamped>();
        if (!msg) continue;
        BodyPose p;
        p.stamp = stamp_or_record_time(msg->header.stamp, m, fell_back);
        const auto& q = msg->pose.orientation;
        p.position = {msg->pose.position.x, msg->pose.position.y, msg->pose.position.z};
        p.orientation = Eigen::Quaterniond(q.w, q.x, q.y, q.z);
        if (p.orientation.norm() < 1e-9) {
          throw InputError(where + ": expected a unit quaternion, found one of norm 0");
        }
        poses.push_back(p);
      } else {
        throw InputError(where +
                         ": expected geometry_msgs/TwistStamped, "
                         "geometry_msgs/TwistWithCovarianceStamped, nav_msgs/Odometry or "
                         "geometry_msgs/PoseStamped, found " +
                         (datatype.empty()
                              ? "no such topic; topics in the bag: " + topics_of_type(bag, "")
                              : datatype));
      }
    }
    check_truth_finite(where, poses, twists);
    if (!poses.empty()) twists = twists_from_poses(poses, where);
    check_truth_twists(where, twists);
    std::vector<double> stamps;
    stamps.reserve(scans_.size());
    for (const Scan& s : scans_) stamps.push_back(s.stamp);
    truth_ = radar_truth_at(twists, options, stamps);
    if (fell_back)
      notes_.push_back(where + ": header stamps of 0 replaced by the bag's record time");
    if (truth_.empty()) {
      throw InputError(where + ": expected its time span [" + std::to_string(twists.front().stamp) +
                       ", " + std::to_string(twists.back().stamp) +
                       "] to overlap the scans', found no scan inside it");
    }
    notes_.push_back(where + ": " + datatype + " -> " + std::to_string(truth_.size()) +
                     " truth rows in the radar frame");
  }

  std::string topic_;
};

}  // namespace

std::unique_ptr<ScanSource> open_bag(const std::filesystem::path& file,
                                     const SourceOptions& options) {
  return std::make_unique<BagScanSource>(file, options);
}

}  // namespace rave::io
