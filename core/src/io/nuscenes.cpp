// The nuScenes radar reader (rave/io/nuscenes.hpp).
#include "rave/io/nuscenes.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "json_fields.hpp"
#include "rave/error.hpp"

namespace rave::io {

namespace {

using json::Json;
using json::Record;

constexpr std::pair<std::string_view, std::string_view> kRadarNames[] = {
    {"RADAR_FRONT", "front"},
    {"RADAR_FRONT_LEFT", "left"},
    {"RADAR_FRONT_RIGHT", "right"},
    {"RADAR_BACK_LEFT", "rear_left"},
    {"RADAR_BACK_RIGHT", "rear_right"}};

// A JSON table: an array of records.
struct JsonTable {
  std::string file;
  Json rows;
  Record record(std::size_t i) const {
    std::string where = file + ": record " + std::to_string(i);
    if (rows[i].is_object() && rows[i].contains("token") && rows[i]["token"].is_string()) {
      where += " (token '" + rows[i]["token"].get<std::string>() + "')";
    }
    return Record(rows[i], where);
  }
};

JsonTable load_array(const std::filesystem::path& file) {
  JsonTable table{file.string(), json::load(file)};
  if (!table.rows.is_array()) {
    throw InputError(table.file + ": expected an array of records, found " +
                     json::describe(table.rows));
  }
  return table;
}

JsonTable load_table(const std::filesystem::path& version, const char* name) {
  return load_array(version / (std::string(name) + ".json"));
}

// Yaw of a (w, x, y, z) quaternion.
double yaw_of(const std::vector<double>& q) {
  return std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
}

double wrap_angle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

struct Sweep {
  int64_t timestamp = 0;
  std::string filename, ego_pose, where;
};

struct SceneRecord {
  std::filesystem::path version;
  std::string token, first_sample;
};

SceneRecord find_scene(const std::filesystem::path& dataroot, const std::string& name) {
  std::string some;
  for (const auto& version : nuscenes_versions(dataroot)) {
    const JsonTable scenes = load_table(version, "scene");
    for (std::size_t i = 0; i < scenes.rows.size(); ++i) {
      const Record r = scenes.record(i);
      if (r.string("name") == name)
        return {version, r.string("token"), r.string("first_sample_token")};
      if (i < 3) some += (some.empty() ? "" : ", ") + r.string("name");
    }
  }
  throw InputError(dataroot.string() + ": expected a scene named '" + name +
                   "' in scene.json, found "
                   "none (e.g. " +
                   some + ")");
}

// Radar calibrated_sensor token -> its mounting (named by the short radar name).
std::map<std::string, RadarMount> radar_mountings(const std::filesystem::path& version) {
  const JsonTable sensors = load_table(version, "sensor");
  std::unordered_map<std::string, std::string> channel_of;
  for (std::size_t i = 0; i < sensors.rows.size(); ++i) {
    const Record r = sensors.record(i);
    const std::string channel = r.string("channel");
    if (channel.starts_with("RADAR_")) channel_of[r.string("token")] = channel;
  }
  const JsonTable calibrated = load_table(version, "calibrated_sensor");
  std::map<std::string, RadarMount> mountings;
  for (std::size_t i = 0; i < calibrated.rows.size(); ++i) {
    const Record r = calibrated.record(i);
    const auto channel = channel_of.find(r.string("sensor_token"));
    if (channel == channel_of.end()) continue;
    const std::vector<double> t = r.numbers("translation", 3);
    mountings[r.string("token")] = make_mount(nuscenes_radar_name(channel->second),
                                              {t[0], t[1], t[2]}, yaw_of(r.numbers("rotation", 4)));
  }
  return mountings;
}

// Each record of a CAN bus file (`<scene>_pose.json`, `<scene>_ms_imu.json`) as `sample(record,
// stamp)`, the stamp its utime in seconds after t0, in file order.
template <class Sample, class Convert>
std::vector<Sample> read_can_bus(const std::filesystem::path& file, int64_t t0, Convert sample) {
  const JsonTable table = load_array(file);
  std::vector<Sample> samples;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const Record r = table.record(i);
    samples.push_back(sample(r, static_cast<double>(r.integer("utime") - t0) / 1e6));
  }
  return samples;
}

std::vector<VehicleSample> vehicle_from_can_bus(const std::filesystem::path& file, int64_t t0) {
  std::optional<double> previous;
  std::vector<VehicleSample> vehicle =
      read_can_bus<VehicleSample>(file, t0, [&](const Record& r, double stamp) {
        if (previous && !(stamp > *previous)) {
          throw InputError(r.where() +
                           ": key 'utime': expected a time after the previous record's, found " +
                           std::to_string(stamp) + " s");
        }
        previous = stamp;
        const std::vector<double> pos = r.numbers("pos", 3), vel = r.numbers("vel", 3),
                                  rate = r.numbers("rotation_rate", 3);
        return VehicleSample{stamp,  pos[0], pos[1], yaw_of(r.numbers("orientation", 4)),
                             vel[0], rate[2]};
      });
  if (vehicle.empty()) throw InputError(file.string() + ": expected CAN bus poses, found none");
  return vehicle;
}

std::vector<ImuSample> imu_from_can_bus(const std::filesystem::path& file, int64_t t0) {
  return read_can_bus<ImuSample>(file, t0, [](const Record& r, double stamp) {
    const std::vector<double> rate = r.numbers("rotation_rate", 3),
                              accel = r.numbers("linear_accel", 3);
    return ImuSample{stamp, rate[2], accel[0], accel[1]};
  });
}

// Vehicle motion from ego poses: forward speed and yaw rate by central differences.
std::vector<VehicleSample> vehicle_from_ego_poses(std::vector<VehicleSample> poses,
                                                  const std::string& where) {
  std::sort(poses.begin(), poses.end(),
            [](const auto& a, const auto& b) { return a.stamp < b.stamp; });
  poses.erase(std::unique(poses.begin(), poses.end(),
                          [](const auto& a, const auto& b) { return a.stamp == b.stamp; }),
              poses.end());
  if (poses.size() < 2)
    throw InputError(where +
                     ": expected at least two ego poses of the scene's radar sweeps, found " +
                     std::to_string(poses.size()));
  std::vector<VehicleSample> vehicle = poses;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const VehicleSample& a = poses[i == 0 ? 0 : i - 1];
    const VehicleSample& b = poses[i + 1 == poses.size() ? i : i + 1];
    const double dt = b.stamp - a.stamp;
    const double c = std::cos(poses[i].yaw), s = std::sin(poses[i].yaw);
    vehicle[i].v = (c * (b.x - a.x) + s * (b.y - a.y)) / dt;
    vehicle[i].yaw_rate = wrap_angle(b.yaw - a.yaw) / dt;
  }
  return vehicle;
}

// The radar sweeps of the scene's samples, by calibrated_sensor token.
std::map<std::string, std::vector<Sweep>> scene_sweeps(
    const std::filesystem::path& version, const std::unordered_set<std::string>& samples,
    const std::map<std::string, RadarMount>& radars) {
  const JsonTable data = load_table(version, "sample_data");
  std::map<std::string, std::vector<Sweep>> sweeps;
  for (std::size_t i = 0; i < data.rows.size(); ++i) {
    const Record r = data.record(i);
    if (samples.count(r.string("sample_token")) == 0) continue;
    const std::string sensor = r.string("calibrated_sensor_token");
    if (radars.count(sensor) == 0) continue;
    sweeps[sensor].push_back(
        {r.integer("timestamp"), r.string("filename"), r.string("ego_pose_token"), r.where()});
  }
  for (auto& [sensor, list] : sweeps) {
    std::stable_sort(list.begin(), list.end(),
                     [](const Sweep& a, const Sweep& b) { return a.timestamp < b.timestamp; });
  }
  return sweeps;
}

// The ego poses named by the sweeps, as planar poses.
std::vector<VehicleSample> sweep_ego_poses(const std::filesystem::path& version,
                                           const std::map<std::string, std::vector<Sweep>>& sweeps,
                                           int64_t t0) {
  std::unordered_set<std::string> wanted;
  for (const auto& [sensor, list] : sweeps) {
    for (const Sweep& s : list) wanted.insert(s.ego_pose);
  }
  const JsonTable poses = load_table(version, "ego_pose");
  std::vector<VehicleSample> out;
  for (std::size_t i = 0; i < poses.rows.size(); ++i) {
    const Record r = poses.record(i);
    if (wanted.count(r.string("token")) == 0) continue;
    const std::vector<double> t = r.numbers("translation", 3);
    out.push_back({static_cast<double>(r.integer("timestamp") - t0) / 1e6, t[0], t[1],
                   yaw_of(r.numbers("rotation", 4)), 0.0, 0.0});
  }
  return out;
}

RadarRecording read_radar(const std::filesystem::path& dataroot, const RadarMount& mounting,
                          const std::vector<Sweep>& sweeps,
                          const std::vector<VehicleSample>& vehicle, int64_t t0) {
  RadarRecording radar{mounting, {}, {}};
  for (const Sweep& sweep : sweeps) {
    const std::filesystem::path file = dataroot / sweep.filename;
    std::error_code error;
    if (!std::filesystem::is_regular_file(file, error)) {
      throw InputError(sweep.where + ": key 'filename': expected an existing PCD file, found " +
                       file.string() + " missing");
    }
    const double stamp = static_cast<double>(sweep.timestamp - t0) / 1e6;
    if (!radar.truth.empty() && !(stamp > radar.truth.back().stamp)) {
      throw InputError(sweep.where +
                       ": key 'timestamp': expected one sweep per time, found two at " +
                       std::to_string(stamp) + " s");
    }
    double v = 0.0, yaw_rate = 0.0;
    interpolate_vehicle(vehicle, stamp, v, yaw_rate);
    radar.truth.push_back({stamp, radar_velocity_on_vehicle(mounting, v, yaw_rate)});
    Scan scan = nuscenes_scan(parse_pcd(json::read_bytes(file), file.string()), file.string());
    scan.stamp = stamp;
    if (scan.size() > 0) radar.scans.push_back(std::move(scan));
  }
  return radar;
}

}  // namespace

bool is_nuscenes_spec(std::string_view spec) { return spec.starts_with(kNuScenesPrefix); }

NuScenesSpec parse_nuscenes_spec(std::string_view spec) {
  const std::string_view rest = spec.substr(kNuScenesPrefix.size());
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t colon = rest.find(':', start);
    parts.push_back(rest.substr(
        start, colon == std::string_view::npos ? std::string_view::npos : colon - start));
    if (colon == std::string_view::npos) break;
    start = colon + 1;
  }
  if (parts.size() < 2 || parts.size() > 3 || parts[0].empty() || parts[1].empty() ||
      (parts.size() == 3 && parts[2].empty())) {
    throw InputError(std::string(spec) +
                     ": expected nuscenes:DATAROOT:SCENE[:RADAR_CHANNEL], e.g. "
                     "nuscenes:/data/nuscenes:scene-0061:RADAR_FRONT");
  }
  NuScenesSpec parsed{std::string(parts[0]), std::string(parts[1]), ""};
  if (parts.size() == 3) parsed.channel = nuscenes_radar_name(parts[2]);
  return parsed;
}

std::string nuscenes_radar_name(std::string_view channel) {
  std::string names;
  for (const auto& [full, short_name] : kRadarNames) {
    if (channel == full || channel == short_name) return std::string(short_name);
    names += (names.empty() ? "" : ", ") + std::string(full);
  }
  throw InputError("nuScenes radar channel: expected one of " + names +
                   " (or front, left, right, "
                   "rear_left, rear_right), found '" +
                   std::string(channel) + "'");
}

Scan nuscenes_scan(const PcdCloud& cloud, const std::string& file) {
  const auto& x = cloud.column("x", file);
  const auto& y = cloud.column("y", file);
  const auto& z = cloud.column("z", file);
  const auto& vx = cloud.column("vx", file);
  const auto& vy = cloud.column("vy", file);
  const auto& dyn_prop = cloud.column("dyn_prop", file);
  Scan scan;
  scan.reserve(cloud.points);
  for (std::size_t i = 0; i < cloud.points; ++i) {
    const double range = std::hypot(x[i], y[i]);
    if (!std::isfinite(range) || !std::isfinite(z[i]) || !std::isfinite(vx[i]) ||
        !std::isfinite(vy[i]) || !(range > 0.0)) {
      throw InputError(file + ": point " + std::to_string(i) +
                       ": fields 'x', 'y', 'z', 'vx', 'vy': "
                       "expected finite numbers away from the radar, found " +
                       std::to_string(x[i]) + ", " + std::to_string(y[i]) + ", " +
                       std::to_string(z[i]) + ", " + std::to_string(vx[i]) + ", " +
                       std::to_string(vy[i]));
    }
    scan.x.push_back(x[i]);
    scan.y.push_back(y[i]);
    scan.z.push_back(z[i]);
    scan.doppler.push_back((x[i] * vx[i] + y[i] * vy[i]) / range);
    const double p = dyn_prop[i];
    scan.label.push_back(p == 1.0 || p == 3.0 || p == 5.0 ? 1 : 0);
  }
  return scan;
}

std::vector<std::filesystem::path> nuscenes_versions(const std::filesystem::path& dataroot) {
  std::vector<std::filesystem::path> versions;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(dataroot, error)) {
    if (entry.is_directory() && std::filesystem::exists(entry.path() / "scene.json")) {
      versions.push_back(entry.path());
    }
  }
  if (error || versions.empty()) {
    throw InputError(dataroot.string() +
                     ": expected a nuScenes data root with a version folder "
                     "(v1.0-mini, v1.0-trainval, ...) holding scene.json, found none");
  }
  std::sort(versions.begin(), versions.end());
  return versions;
}

std::vector<std::string> nuscenes_scene_names(const std::filesystem::path& dataroot) {
  std::vector<std::string> names;
  for (const auto& version : nuscenes_versions(dataroot)) {
    const JsonTable scenes = load_table(version, "scene");
    for (std::size_t i = 0; i < scenes.rows.size(); ++i)
      names.push_back(scenes.record(i).string("name"));
  }
  return names;
}

RigRecording read_nuscenes_scene(const std::filesystem::path& dataroot, const std::string& scene) {
  const SceneRecord record = find_scene(dataroot, scene);
  const JsonTable samples = load_table(record.version, "sample");
  std::unordered_set<std::string> scene_samples;
  int64_t t0 = -1;
  for (std::size_t i = 0; i < samples.rows.size(); ++i) {
    const Record r = samples.record(i);
    if (r.string("scene_token") != record.token) continue;
    scene_samples.insert(r.string("token"));
    if (r.string("token") == record.first_sample) t0 = r.integer("timestamp");
  }
  if (t0 < 0) {
    throw InputError(samples.file + ": expected the first sample '" + record.first_sample +
                     "' of " + scene + ", found none");
  }
  const auto mountings = radar_mountings(record.version);
  const auto sweeps = scene_sweeps(record.version, scene_samples, mountings);
  if (sweeps.empty())
    throw InputError(record.version.string() + ": sample_data.json: expected RADAR_* sweeps of " +
                     scene + ", found none");
  RigRecording rig;
  rig.name = scene;
  const std::filesystem::path can_bus = dataroot / "can_bus";
  if (std::filesystem::exists(can_bus / (scene + "_pose.json"))) {
    rig.vehicle = vehicle_from_can_bus(can_bus / (scene + "_pose.json"), t0);
  } else {
    rig.vehicle = vehicle_from_ego_poses(sweep_ego_poses(record.version, sweeps, t0),
                                         (record.version / "ego_pose.json").string());
  }
  if (std::filesystem::exists(can_bus / (scene + "_ms_imu.json"))) {
    rig.imu = imu_from_can_bus(can_bus / (scene + "_ms_imu.json"), t0);
  }
  for (const auto& [full, short_name] : kRadarNames) {
    for (const auto& [sensor, list] : sweeps) {
      const RadarMount& mounting = mountings.at(sensor);
      if (mounting.name == short_name)
        rig.radars.push_back(read_radar(dataroot, mounting, list, rig.vehicle, t0));
    }
  }
  return rig;
}

std::unique_ptr<ScanSource> open_nuscenes(std::string_view spec, const SourceOptions& options) {
  const NuScenesSpec parsed = parse_nuscenes_spec(spec);
  if (parsed.channel.empty()) {
    throw InputError(std::string(spec) +
                     ": expected one radar (nuscenes:DATAROOT:SCENE:RADAR_FRONT) "
                     "for a scan source, found the whole scene (a rig: rave convert reads it)");
  }
  return make_rig_radar_source(spec, read_nuscenes_scene(parsed.dataroot, parsed.scene),
                               parsed.channel, options);
}

}  // namespace rave::io
