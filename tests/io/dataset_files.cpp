#include "dataset_files.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace rave::test {

void write_file(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  out << text;
}

namespace {

// A packed HDF5 compound table built member by member, written as it is.
class PackedTable {
 public:
  struct Member {
    std::string name;
    hid_t type;  // a predefined little-endian type, or a string type of `size` bytes
    std::size_t size;
  };
  explicit PackedTable(std::vector<Member> members) : members_(std::move(members)) {
    for (const Member& m : members_) row_ += m.size;
  }
  template <typename T>
  void put(T value) {
    const auto* bytes = reinterpret_cast<const char*>(&value);
    data_.insert(data_.end(), bytes, bytes + sizeof value);
  }
  void put_text(const std::string& text, std::size_t size) {
    std::string padded = text.substr(0, size);
    padded.resize(size, '\0');
    data_.insert(data_.end(), padded.begin(), padded.end());
  }
  void put_member(const Member& m, double value) {
    if (H5Tget_class(m.type) == H5T_STRING) {
      put_text(std::to_string(value), m.size);
    } else if (m.size == 4 && H5Tget_class(m.type) == H5T_FLOAT) {
      put(static_cast<float>(value));
    } else if (H5Tget_class(m.type) == H5T_FLOAT) {
      put(value);
    } else if (m.size == 1) {
      put(static_cast<uint8_t>(value));
    } else {
      put(static_cast<uint64_t>(value));
    }
  }
  const std::vector<Member>& members() const { return members_; }

  void write(hid_t file, const char* name) const {
    const hid_t type = H5Tcreate(H5T_COMPOUND, row_);
    std::size_t offset = 0;
    for (const Member& m : members_) {
      H5Tinsert(type, m.name.c_str(), offset, m.type);
      offset += m.size;
    }
    const hsize_t rows[1] = {row_ == 0 ? 0 : data_.size() / row_};
    const hid_t space = H5Screate_simple(1, rows, nullptr);
    const hid_t dataset =
        H5Dcreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (dataset < 0) throw std::runtime_error("test HDF5: cannot create " + std::string(name));
    if (rows[0] > 0) H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data_.data());
    H5Dclose(dataset);
    H5Sclose(space);
    H5Tclose(type);
  }

 private:
  std::vector<Member> members_;
  std::vector<char> data_;
  std::size_t row_ = 0;
};

hid_t string_type(std::size_t size) {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, size);
  return t;
}

PackedTable::Member float_member(const std::string& name, const RadarScenesFiles& f) {
  if (name == f.string_member) return {name, string_type(8), 8};
  return f.float32 ? PackedTable::Member{name, H5T_IEEE_F32LE, 4}
                   : PackedTable::Member{name, H5T_IEEE_F64LE, 8};
}

PackedTable detection_table(const RadarScenesFiles& f) {
  std::vector<PackedTable::Member> members = {{"timestamp", H5T_STD_U64LE, 8},
                                              {"sensor_id", H5T_STD_U8LE, 1}};
  for (const char* name : {"range_sc", "azimuth_sc", "rcs", "vr", "vr_compensated", "x_cc", "y_cc",
                           "x_seq", "y_seq"}) {
    members.push_back(float_member(name, f));
  }
  members.push_back({"uuid", string_type(16), 16});
  members.push_back({"track_id", string_type(16), 16});
  members.push_back({"label_id", H5T_STD_U8LE, 1});
  PackedTable table(members);
  for (const RsDetection& d : f.detections) {
    const double values[] = {static_cast<double>(d.timestamp),
                             static_cast<double>(d.sensor),
                             d.range,
                             d.azimuth,
                             d.rcs,
                             d.vr,
                             0.0,
                             0.0,
                             0.0,
                             0.0,
                             0.0,
                             0.0,
                             0.0,
                             static_cast<double>(d.label_id)};
    for (std::size_t k = 0; k < table.members().size(); ++k) {
      const auto& m = table.members()[k];
      if (m.name == "timestamp") {
        table.put(static_cast<uint64_t>(d.timestamp));  // exact, not through a double
      } else if (m.name == "uuid" || m.name == "track_id") {
        table.put_text("b'0123'", m.size);
      } else {
        table.put_member(m, values[k]);
      }
    }
  }
  return table;
}

PackedTable odometry_table(const RadarScenesFiles& f) {
  std::vector<PackedTable::Member> members = {{"timestamp", H5T_STD_U64LE, 8}};
  for (const char* name : {"x_seq", "y_seq", "yaw_seq", "vx", "yaw_rate"})
    members.push_back(float_member(name, f));
  PackedTable table(members);
  for (const RsOdometry& o : f.odometry) {
    table.put(static_cast<uint64_t>(o.timestamp));
    const double values[] = {o.x, o.y, o.yaw, o.vx, o.yaw_rate};
    for (std::size_t k = 0; k < 5; ++k) table.put_member(table.members()[k + 1], values[k]);
  }
  return table;
}

std::string number(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

std::string quaternion_of_yaw(double yaw) {
  return "[" + number(std::cos(yaw / 2)) + ", 0.0, 0.0, " + number(std::sin(yaw / 2)) + "]";
}

}  // namespace

void add_scene(RadarScenesFiles& files, int64_t timestamp, int sensor,
               const std::vector<RsDetection>& detections) {
  RsScene scene{timestamp, sensor, files.detections.size(),
                files.detections.size() + detections.size()};
  for (RsDetection d : detections) {
    d.timestamp = timestamp;
    d.sensor = sensor;
    files.detections.push_back(d);
  }
  files.scenes.push_back(scene);
}

void write_radarscenes(const RadarScenesFiles& f, const fs::path& sequence_dir) {
  fs::create_directories(sequence_dir);
  const hid_t file =
      H5Fcreate((sequence_dir / "radar_data.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f.omit_table != "radar_data") detection_table(f).write(file, "radar_data");
  if (f.omit_table != "odometry") odometry_table(f).write(file, "odometry");
  H5Fclose(file);
  std::string scenes =
      "{\"sequence_name\": \"" + f.sequence_name + "\", \"category\": \"train\", " +
      "\"first_timestamp\": " + std::to_string(f.first_timestamp) +
      ", \"last_timestamp\": " + std::to_string(f.scenes.empty() ? 0 : f.scenes.back().timestamp) +
      ", \"scenes\": {";
  for (std::size_t k = 0; k < f.scenes.size(); ++k) {
    const RsScene& s = f.scenes[k];
    scenes += std::string(k ? ", " : "") + "\"" + std::to_string(s.timestamp) +
              "\": {\"sensor_id\": " + std::to_string(s.sensor) +
              ", \"timestamp\": " + std::to_string(s.timestamp) + ", \"radar_indices\": [" +
              std::to_string(s.begin) + ", " + std::to_string(s.end) +
              "], \"odometry_index\": 0, \"image_name\": \"x.jpg\"}";
  }
  write_file(sequence_dir / "scenes.json", scenes + "}}\n");
  std::string sensors = "{";
  for (std::size_t k = 0; k < f.sensors.size(); ++k) {
    const RsSensor& s = f.sensors[k];
    sensors += std::string(k ? ", " : "") + "\"radar_" + std::to_string(s.id) +
               "\": {\"id\": " + std::to_string(s.id) + ", \"x\": " + number(s.x) +
               ", \"y\": " + number(s.y) + ", \"yaw\": " + number(s.yaw) + "}";
  }
  write_file(sequence_dir.parent_path() / "sensors.json", sensors + "}\n");
}

std::string pcd_bytes(const std::vector<NsPoint>& points, bool float64) {
  const char* f = float64 ? "8" : "4";
  std::string text = std::string("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n") +
                     "FIELDS x y z dyn_prop id rcs vx vy vx_comp vy_comp\n" + "SIZE " + f + " " +
                     f + " " + f + " 1 2 " + f + " " + f + " " + f + " " + f + " " + f + "\n" +
                     "TYPE F F F I I F F F F F\nCOUNT 1 1 1 1 1 1 1 1 1 1\nWIDTH " +
                     std::to_string(points.size()) +
                     "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                     std::to_string(points.size()) + "\nDATA binary\n";
  const auto put_float = [&](double v) {
    if (float64) {
      text.append(reinterpret_cast<const char*>(&v), 8);
    } else {
      const float x = static_cast<float>(v);
      text.append(reinterpret_cast<const char*>(&x), 4);
    }
  };
  for (const NsPoint& p : points) {
    put_float(p.x);
    put_float(p.y);
    put_float(0.0);
    const int8_t dyn = static_cast<int8_t>(p.dyn_prop);
    text.append(reinterpret_cast<const char*>(&dyn), 1);
    const int16_t id = 7;
    text.append(reinterpret_cast<const char*>(&id), 2);
    put_float(p.rcs);
    put_float(p.vx);
    put_float(p.vy);
    put_float(0.0);
    put_float(0.0);
  }
  return text;
}

void write_nuscenes(const NuScenesFiles& f, const fs::path& dataroot) {
  const fs::path version = dataroot / "v1.0-mini";
  fs::create_directories(version);
  write_file(
      version / "scene.json",
      "[{\"token\": \"scene0\", \"log_token\": \"log0\", \"nbr_samples\": 2, "
      "\"first_sample_token\": \"sample0\", \"last_sample_token\": \"sample1\", \"name\": \"" +
          f.scene +
          "\", \"description\": \"test\"}, {\"token\": \"other\", \"name\": \"scene-9999\", "
          "\"first_sample_token\": \"sampleX\", \"last_sample_token\": \"sampleX\"}]\n");
  write_file(
      version / "sample.json",
      "[{\"token\": \"sample0\", \"timestamp\": " + std::to_string(f.first_sample_timestamp) +
          ", \"prev\": \"\", \"next\": \"sample1\", "
          "\"scene_token\": \"scene0\"}, {\"token\": \"sample1\", \"timestamp\": " +
          std::to_string(f.first_sample_timestamp + 500000) +
          ", \"prev\": \"sample0\", \"next\": \"\", "
          "\"scene_token\": \"scene0\"}, {\"token\": \"sampleX\", \"timestamp\": 1, "
          "\"scene_token\": \"other\"}]\n");
  std::string sensors = "[", calibrated = "[";
  for (std::size_t k = 0; k < f.mountings.size(); ++k) {
    const auto& [channel, m] = f.mountings[k];
    sensors += std::string(k ? ", " : "") + "{\"token\": \"sensor_" + channel +
               "\", \"channel\": \"" + channel + "\", \"modality\": \"radar\"}";
    calibrated += std::string(k ? ", " : "") + "{\"token\": \"calib_" + channel +
                  "\", \"sensor_token\": \"sensor_" + channel + "\", \"translation\": [" +
                  number(m.translation.x()) + ", " + number(m.translation.y()) + ", " +
                  number(m.translation.z()) + "], \"rotation\": " + quaternion_of_yaw(m.yaw) +
                  ", \"camera_intrinsic\": []}";
  }
  sensors +=
      ", {\"token\": \"sensor_lidar\", \"channel\": \"LIDAR_TOP\", \"modality\": \"lidar\"}]\n";
  write_file(version / "sensor.json", sensors);
  write_file(version / "calibrated_sensor.json", calibrated + "]\n");
  std::string data = "[", ego = "[";
  for (std::size_t k = 0; k < f.sweeps.size(); ++k) {
    const NsSweep& s = f.sweeps[k];
    const std::string token = "sd" + std::to_string(k);
    const std::string filename = "sweeps/" + s.channel + "/" + token + ".pcd";
    const bool second_half = s.timestamp >= f.first_sample_timestamp + 250000;
    data += std::string(k ? ", " : "") + "{\"token\": \"" + token + "\", \"sample_token\": \"" +
            (second_half ? "sample1" : "sample0") + "\", \"ego_pose_token\": \"ego" +
            std::to_string(k) + "\", \"calibrated_sensor_token\": \"calib_" + s.channel +
            "\", \"timestamp\": " + std::to_string(s.timestamp) +
            ", \"fileformat\": \"pcd\", \"is_key_frame\": false, \"height\": 0, "
            "\"width\": 0, \"filename\": \"" +
            filename + "\", \"prev\": \"\", \"next\": \"\"}";
    ego += std::string(k ? ", " : "") + "{\"token\": \"ego" + std::to_string(k) +
           "\", \"timestamp\": " + std::to_string(s.timestamp) +
           ", \"rotation\": " + quaternion_of_yaw(s.ego_yaw) + ", \"translation\": [" +
           number(s.ego_x) + ", " + number(s.ego_y) + ", 0.0]}";
    write_file(dataroot / filename, pcd_bytes(s.points, f.float64_pcd));
  }
  write_file(version / "sample_data.json", data + "]\n");
  write_file(version / "ego_pose.json", ego + "]\n");
  if (!f.can_pose.empty()) {
    std::string pose = "[";
    for (std::size_t k = 0; k < f.can_pose.size(); ++k) {
      const NsCanPose& p = f.can_pose[k];
      pose += std::string(k ? ", " : "") + "{\"utime\": " + std::to_string(p.utime) +
              ", \"pos\": [" + number(p.x) + ", " + number(p.y) +
              ", 0.0], \"orientation\": " + quaternion_of_yaw(p.yaw) + ", \"vel\": [" +
              number(p.v) +
              ", 0.0, 0.0], \"accel\": [0.0, 0.0, 9.8], \"rotation_rate\": [0.0, 0.0, " +
              number(p.yaw_rate) + "]}";
    }
    write_file(dataroot / "can_bus" / (f.scene + "_pose.json"), pose + "]\n");
  }
  if (!f.imu.empty()) {
    std::string imu = "[";
    for (std::size_t k = 0; k < f.imu.size(); ++k) {
      const NsImu& s = f.imu[k];
      imu += std::string(k ? ", " : "") + "{\"utime\": " + std::to_string(s.utime) +
             ", \"linear_accel\": [" + number(s.ax) + ", " + number(s.ay) +
             ", 9.8], \"q\": [1.0, 0.0, 0.0, 0.0], \"rotation_rate\": [0.0, 0.0, " +
             number(s.gyro_z) + "]}";
    }
    write_file(dataroot / "can_bus" / (f.scene + "_ms_imu.json"), imu + "]\n");
  }
}

}  // namespace rave::test

#include <algorithm>
#include <map>

#include "rave/io/nuscenes.hpp"
#include "rave/motion/trajectory_io.hpp"
#include "rave/rig.hpp"

namespace rave::test {

CanonicalRig read_canonical_rig(const fs::path& radars_toml) {
  CanonicalRig out;
  for (const RadarMount& mount : load_rig(radars_toml).radars) {
    if (!fs::exists(mount.folder / "scans.csv")) continue;  // a truth-only radar of an excerpt
    io::RadarRecording radar;
    radar.mounting = mount;
    const auto source = io::open_source(mount.folder);
    radar.scans = io::read_all(*source);
    radar.truth = *source->truth();
    out.rig.radars.push_back(std::move(radar));
  }
  for (const motion::VehicleSample& s :
       motion::read_vehicle_csv(radars_toml.parent_path() / "vehicle.csv")) {
    out.rig.vehicle.push_back({s.pose.stamp, s.pose.x, s.pose.y, s.pose.yaw, s.speed, s.yaw_rate});
  }
  return out;
}

namespace {

int64_t micros(double stamp, int64_t start) { return start + std::llround(stamp * 1e6); }

// The scan of `radar` at `stamp`, or nullptr when that scan had no detections.
const Scan* scan_at(const io::RadarRecording& radar, double stamp) {
  const auto it = std::find_if(radar.scans.begin(), radar.scans.end(),
                               [&](const Scan& s) { return s.stamp == stamp; });
  return it == radar.scans.end() ? nullptr : &*it;
}

}  // namespace

RadarScenesFiles radarscenes_from(const io::RigRecording& rig, int64_t start, bool float32) {
  RadarScenesFiles f;
  f.sequence_name = "sequence_108";
  f.first_timestamp = start;
  f.float32 = float32;
  std::multimap<int64_t, std::pair<int, const Scan*>> scenes;
  for (const io::RadarRecording& radar : rig.radars) {
    const int id = std::stoi(radar.mounting.name.substr(5));  // radarN
    f.sensors.push_back(
        {id, radar.mounting.translation.x(), radar.mounting.translation.y(), radar.mounting.yaw});
    for (const TruthSample& t : radar.truth)
      scenes.insert({micros(t.stamp, start), {id, scan_at(radar, t.stamp)}});
  }
  for (const auto& [timestamp, scene] : scenes) {
    std::vector<RsDetection> detections;
    if (scene.second != nullptr) {
      const Scan& s = *scene.second;
      for (std::size_t i = 0; i < s.size(); ++i) {
        detections.push_back({0, scene.first, std::hypot(s.x[i], s.y[i]),
                              std::atan2(s.y[i], s.x[i]), 0.0, s.doppler[i],
                              s.label[i] == 1 ? 11 : 0});
      }
    }
    add_scene(f, timestamp, scene.first, detections);
  }
  for (const io::VehicleSample& v : rig.vehicle) {
    f.odometry.push_back({micros(v.stamp, start), v.x, v.y, v.yaw, v.v, v.yaw_rate});
  }
  return f;
}

NuScenesFiles nuscenes_from(const io::RigRecording& rig, int64_t start, bool float64_pcd) {
  const std::map<std::string, std::string> channels = {{"front", "RADAR_FRONT"},
                                                       {"left", "RADAR_FRONT_LEFT"},
                                                       {"right", "RADAR_FRONT_RIGHT"},
                                                       {"rear_left", "RADAR_BACK_LEFT"},
                                                       {"rear_right", "RADAR_BACK_RIGHT"}};
  NuScenesFiles f;
  f.scene = "scene-0061";
  f.first_sample_timestamp = start;
  f.float64_pcd = float64_pcd;
  for (const io::RadarRecording& radar : rig.radars) {
    const std::string channel = channels.at(radar.mounting.name);
    f.mountings.push_back({channel, radar.mounting});
    for (const TruthSample& t : radar.truth) {
      NsSweep sweep;
      sweep.channel = channel;
      sweep.timestamp = micros(t.stamp, start);
      if (const Scan* s = scan_at(radar, t.stamp)) {
        for (std::size_t i = 0; i < s->size(); ++i) {
          const double r = std::hypot(s->x[i], s->y[i]);
          sweep.points.push_back({s->x[i], s->y[i], s->doppler[i] * s->x[i] / r,
                                  s->doppler[i] * s->y[i] / r, 0.0, s->label[i] == 1 ? 1 : 0});
        }
      }
      f.sweeps.push_back(sweep);
    }
  }
  for (const io::VehicleSample& v : rig.vehicle) {
    f.can_pose.push_back({micros(v.stamp, start), v.x, v.y, v.yaw, v.v, v.yaw_rate});
  }
  return f;
}

}  // namespace rave::test
