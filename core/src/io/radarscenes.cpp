// The RadarScenes reader (rave/io/radarscenes.hpp): HDF5 through the HDF5 C library, JSON
// through nlohmann::json.
#include "rave/io/radarscenes.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "json_fields.hpp"
#include "rave/error.hpp"

namespace rave::io {

namespace {

// An HDF5 handle closed by its own close function.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// HDF5 prints its error stack on stderr by default; rave reports its own messages instead.
void silence_hdf5() {
  static const bool silenced = [] { return H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) >= 0; }();
  (void)silenced;
}

// One HDF5 compound table, read member by member into native arrays.
class Hdf5Table {
 public:
  Hdf5Table(hid_t file, const std::string& file_name, const char* name)
      : where_(file_name + ": table '" + std::string(name) + "'"),
        dataset_(H5Lexists(file, name, H5P_DEFAULT) > 0 ? H5Dopen2(file, name, H5P_DEFAULT) : -1,
                 &H5Dclose),
        type_(dataset_.ok() ? H5Dget_type(dataset_.get()) : -1, &H5Tclose) {
    if (!dataset_.ok()) throw InputError(where_ + ": expected this dataset, found none");
    if (!type_.ok() || H5Tget_class(type_.get()) != H5T_COMPOUND) {
      throw InputError(where_ +
                       ": expected a compound table (one member per column), found another type");
    }
    Handle space(H5Dget_space(dataset_.get()), &H5Sclose);
    hsize_t dims[1] = {0};
    if (!space.ok() || H5Sget_simple_extent_ndims(space.get()) != 1 ||
        H5Sget_simple_extent_dims(space.get(), dims, nullptr) != 1) {
      throw InputError(where_ + ": expected a one-dimensional table of rows, found another shape");
    }
    rows_ = static_cast<std::size_t>(dims[0]);
  }

  std::size_t rows() const { return rows_; }

  // Member `name` converted to `native` (H5T_NATIVE_DOUBLE or H5T_NATIVE_INT64).
  template <typename T>
  std::vector<T> column(const char* name, hid_t native) const {
    const int index = H5Tget_member_index(type_.get(), name);
    if (index < 0) throw InputError(where_ + ": expected a member '" + name + "', found none");
    Handle member(H5Tget_member_type(type_.get(), static_cast<unsigned>(index)), &H5Tclose);
    const H5T_class_t kind = member.ok() ? H5Tget_class(member.get()) : H5T_NO_CLASS;
    if (kind != H5T_INTEGER && kind != H5T_FLOAT) {
      throw InputError(where_ + ": member '" + name + "': expected an integer or float, found " +
                       class_name(kind));
    }
    Handle memory(H5Tcreate(H5T_COMPOUND, sizeof(T)), &H5Tclose);
    std::vector<T> values(rows_);
    if (!memory.ok() || H5Tinsert(memory.get(), name, 0, native) < 0 ||
        (rows_ > 0 &&
         H5Dread(dataset_.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)) {
      throw InputError(where_ + ": member '" + name + "': cannot read it (damaged file?)");
    }
    return values;
  }

 private:
  static std::string class_name(H5T_class_t kind) {
    switch (kind) {
      case H5T_STRING:
        return "a string";
      case H5T_COMPOUND:
        return "a compound";
      case H5T_ARRAY:
        return "an array";
      case H5T_ENUM:
        return "an enum";
      default:
        return "another type";
    }
  }

  std::string where_;
  Handle dataset_, type_;
  std::size_t rows_ = 0;
};

std::string sensor_name(int id) { return "radar" + std::to_string(id); }

// The odometry row nearest in time to `t` (the earlier one on a tie).
std::size_t nearest_odometry(const RadarScenesOdometry& odometry, int64_t t) {
  const auto& stamps = odometry.timestamp;
  const auto after = std::lower_bound(stamps.begin(), stamps.end(), t);
  if (after == stamps.begin()) return 0;
  if (after == stamps.end()) return stamps.size() - 1;
  const auto before = after - 1;
  return static_cast<std::size_t>((*after - t < t - *before ? after : before) - stamps.begin());
}

void check_odometry(const RadarScenesOdometry& odometry, const std::string& h5_name) {
  const std::string where = h5_name + ": table 'odometry'";
  if (odometry.timestamp.empty()) throw InputError(where + ": expected odometry rows, found none");
  for (std::size_t i = 0; i < odometry.timestamp.size(); ++i) {
    if (i > 0 && !(odometry.timestamp[i] > odometry.timestamp[i - 1])) {
      throw InputError(where + ": row " + std::to_string(i) +
                       ": member 'timestamp': expected a time after the previous row's " +
                       std::to_string(odometry.timestamp[i - 1]) + ", found " +
                       std::to_string(odometry.timestamp[i]));
    }
    for (const auto& [member, column] : {std::pair{"x_seq", &odometry.x},
                                         {"y_seq", &odometry.y},
                                         {"yaw_seq", &odometry.yaw},
                                         {"vx", &odometry.vx},
                                         {"yaw_rate", &odometry.yaw_rate}}) {
      if (!std::isfinite((*column)[i])) {
        throw InputError(where + ": row " + std::to_string(i) + ": member '" + member +
                         "': expected a finite number, found " + std::to_string((*column)[i]));
      }
    }
  }
}

// The scene's detections as a scan; InputError naming the row and member of a bad one.
Scan scene_scan(const RadarScenesScene& scene, const RadarScenesDetections& d, double stamp,
                const std::string& h5_name) {
  Scan scan;
  scan.stamp = stamp;
  scan.reserve(scene.end - scene.begin);
  for (std::size_t i = scene.begin; i < scene.end; ++i) {
    const std::string where = h5_name + ": table 'radar_data': row " + std::to_string(i);
    if (d.timestamp[i] != scene.timestamp || d.sensor_id[i] != scene.sensor_id) {
      throw InputError(
          where + ": expected a detection of the scene at " + std::to_string(scene.timestamp) +
          " of sensor " + std::to_string(scene.sensor_id) + " (scenes.json radar_indices), found " +
          std::to_string(d.timestamp[i]) + " of sensor " + std::to_string(d.sensor_id[i]));
    }
    if (!std::isfinite(d.range[i]) || !(d.range[i] > 0.0) || !std::isfinite(d.azimuth[i]) ||
        !std::isfinite(d.vr[i])) {
      throw InputError(where +
                       ": members 'range_sc', 'azimuth_sc', 'vr': expected finite numbers "
                       "and a range > 0, found " +
                       std::to_string(d.range[i]) + ", " + std::to_string(d.azimuth[i]) + ", " +
                       std::to_string(d.vr[i]));
    }
    scan.x.push_back(d.range[i] * std::cos(d.azimuth[i]));
    scan.y.push_back(d.range[i] * std::sin(d.azimuth[i]));
    scan.z.push_back(0.0);
    scan.doppler.push_back(d.vr[i]);
    scan.label.push_back(d.label_id[i] == kRadarScenesStaticLabel ? 1 : 0);
  }
  return scan;
}

}  // namespace

bool is_radarscenes_spec(std::string_view spec) { return spec.starts_with(kRadarScenesPrefix); }

RadarScenesSpec parse_radarscenes_spec(std::string_view spec) {
  std::string_view rest = spec.substr(kRadarScenesPrefix.size());
  RadarScenesSpec parsed;
  const std::size_t colon = rest.rfind(':');
  if (colon != std::string_view::npos && rest.substr(colon + 1).starts_with("radar")) {
    parsed.radar = std::string(rest.substr(colon + 1));
    rest = rest.substr(0, colon);
  }
  if (rest.empty()) {
    throw InputError(std::string(spec) +
                     ": expected radarscenes:SEQUENCE_DIR[:radarN], found no folder");
  }
  parsed.sequence = std::string(rest);
  return parsed;
}

namespace {

// The float columns of radar_data.h5's two tables and the members they are read into (each table
// also has an integer `timestamp`).
template <class Tables>
using DoubleColumn = std::pair<std::vector<double> Tables::*, const char*>;
using Detections = RadarScenesDetections;
using Odometry = RadarScenesOdometry;
constexpr DoubleColumn<Detections> kDetectionColumns[] = {{&Detections::sensor_id, "sensor_id"},
                                                          {&Detections::range, "range_sc"},
                                                          {&Detections::azimuth, "azimuth_sc"},
                                                          {&Detections::rcs, "rcs"},
                                                          {&Detections::vr, "vr"},
                                                          {&Detections::label_id, "label_id"}};
constexpr DoubleColumn<Odometry> kOdometryColumns[] = {{&Odometry::x, "x_seq"},
                                                       {&Odometry::y, "y_seq"},
                                                       {&Odometry::yaw, "yaw_seq"},
                                                       {&Odometry::vx, "vx"},
                                                       {&Odometry::yaw_rate, "yaw_rate"}};

template <class Tables, std::size_t N>
void read_table(hid_t file, const std::string& file_name, const char* name,
                const DoubleColumn<Tables> (&columns)[N], Tables& out) {
  const Hdf5Table table(file, file_name, name);
  out.timestamp = table.column<int64_t>("timestamp", H5T_NATIVE_INT64);
  for (const auto& [member, column] : columns)
    out.*member = table.column<double>(column, H5T_NATIVE_DOUBLE);
}

}  // namespace

void read_radarscenes_tables(const std::filesystem::path& h5_file, RadarScenesDetections& d,
                             RadarScenesOdometry& o) {
  silence_hdf5();
  const std::string name = h5_file.string();
  std::error_code error;
  if (!std::filesystem::is_regular_file(h5_file, error)) {
    throw InputError(name + ": expected the sequence's HDF5 file, found none");
  }
  Handle file(H5Fopen(name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), &H5Fclose);
  if (!file.ok())
    throw InputError(
        name + ": expected an HDF5 file, found one HDF5 cannot open (damaged or another format)");
  read_table(file.get(), name, "radar_data", kDetectionColumns, d);
  read_table(file.get(), name, "odometry", kOdometryColumns, o);
}

RadarScenesIndex parse_radarscenes_scenes(std::string_view text, const std::string& file) {
  const json::Json root = json::parse(text, file);
  const json::Record top(root, file);
  RadarScenesIndex index;
  index.sequence_name = top.has("sequence_name") ? top.string("sequence_name") : "";
  index.first_timestamp = top.integer("first_timestamp");
  const json::Json& scenes = top.member("scenes");
  if (!scenes.is_object()) {
    throw InputError(file + ": key 'scenes': expected an object keyed by timestamp, found " +
                     json::describe(scenes));
  }
  for (const auto& [key, value] : scenes.items()) {
    const json::Record scene(value, file + ": scene '" + key + "'");
    RadarScenesScene s;
    s.timestamp = scene.integer("timestamp");
    const int64_t sensor = scene.integer("sensor_id");
    if (sensor < 0 || sensor > 255) {
      throw InputError(scene.where() + ": key 'sensor_id': expected 0-255, found " +
                       std::to_string(sensor));
    }
    s.sensor_id = static_cast<int>(sensor);
    const std::vector<double> rows = scene.numbers("radar_indices", 2);
    if (rows[0] < 0 || rows[1] < rows[0] || rows[0] != std::floor(rows[0]) ||
        rows[1] != std::floor(rows[1]) || rows[1] > 9e15) {
      throw InputError(scene.where() +
                       ": key 'radar_indices': expected [begin, end] rows with "
                       "0 <= begin <= end, found [" +
                       std::to_string(rows[0]) + ", " + std::to_string(rows[1]) + "]");
    }
    s.begin = static_cast<std::size_t>(rows[0]);
    s.end = static_cast<std::size_t>(rows[1]);
    index.scenes.push_back(s);
  }
  std::stable_sort(index.scenes.begin(), index.scenes.end(),
                   [](const RadarScenesScene& a, const RadarScenesScene& b) {
                     return a.timestamp < b.timestamp;
                   });
  return index;
}

std::vector<RadarScenesSensor> parse_radarscenes_sensors(std::string_view text,
                                                         const std::string& file) {
  const json::Json root = json::parse(text, file);
  if (!root.is_object()) {
    throw InputError(file + ": expected an object of radar_N records, found " +
                     json::describe(root));
  }
  std::vector<RadarScenesSensor> sensors;
  for (const auto& [key, value] : root.items()) {
    const json::Record record(value, file + ": '" + key + "'");
    RadarScenesSensor s;
    const int64_t id = record.integer("id");
    if (id < 0 || id > 255) {
      throw InputError(record.where() + ": key 'id': expected 0-255, found " + std::to_string(id));
    }
    s.id = static_cast<int>(id);
    s.mounting = make_mount(sensor_name(s.id), {record.number("x"), record.number("y"), 0.0},
                            record.number("yaw"));
    sensors.push_back(s);
  }
  std::sort(sensors.begin(), sensors.end(),
            [](const RadarScenesSensor& a, const RadarScenesSensor& b) { return a.id < b.id; });
  return sensors;
}

RigRecording assemble_radarscenes(const RadarScenesIndex& index, const RadarScenesDetections& d,
                                  const RadarScenesOdometry& odometry,
                                  const std::vector<RadarScenesSensor>& sensors,
                                  const std::string& h5_name) {
  check_odometry(odometry, h5_name);
  RigRecording rig;
  rig.name = index.sequence_name;
  const auto seconds = [&](int64_t t) {
    return static_cast<double>(t - index.first_timestamp) / 1e6;
  };
  for (std::size_t i = 0; i < odometry.timestamp.size(); ++i) {
    rig.vehicle.push_back({seconds(odometry.timestamp[i]), odometry.x[i], odometry.y[i],
                           odometry.yaw[i], odometry.vx[i], odometry.yaw_rate[i]});
  }
  for (const RadarScenesSensor& sensor : sensors) rig.radars.push_back({sensor.mounting, {}, {}});
  for (const RadarScenesScene& scene : index.scenes) {
    const auto radar =
        std::find_if(sensors.begin(), sensors.end(),
                     [&](const RadarScenesSensor& s) { return s.id == scene.sensor_id; });
    if (radar == sensors.end()) {
      throw InputError(h5_name + ": scenes.json: scene at " + std::to_string(scene.timestamp) +
                       ": key 'sensor_id': expected a sensor of sensors.json, found " +
                       std::to_string(scene.sensor_id));
    }
    if (scene.end > d.timestamp.size()) {
      throw InputError(h5_name + ": scenes.json: scene at " + std::to_string(scene.timestamp) +
                       ": key 'radar_indices': expected rows within the " +
                       std::to_string(d.timestamp.size()) +
                       " rows of table 'radar_data', found end " + std::to_string(scene.end));
    }
    RadarRecording& target = rig.radars[static_cast<std::size_t>(radar - sensors.begin())];
    const double stamp = seconds(scene.timestamp);
    const std::size_t k = nearest_odometry(odometry, scene.timestamp);
    target.truth.push_back(
        {stamp, radar_velocity_on_vehicle(target.mounting, odometry.vx[k], odometry.yaw_rate[k])});
    if (scene.end > scene.begin) target.scans.push_back(scene_scan(scene, d, stamp, h5_name));
  }
  std::erase_if(rig.radars, [](const RadarRecording& r) { return r.truth.empty(); });
  for (const RadarRecording& r : rig.radars) {
    for (std::size_t k = 1; k < r.truth.size(); ++k) {
      if (r.truth[k].stamp == r.truth[k - 1].stamp) {
        throw InputError(h5_name + ": scenes.json: expected one scene per timestamp of " +
                         r.mounting.name + ", found two at " + std::to_string(r.truth[k].stamp) +
                         " s");
      }
    }
  }
  return rig;
}

std::filesystem::path find_radarscenes_sensors(const std::filesystem::path& sequence_dir) {
  std::error_code error;
  for (const auto& candidate :
       {sequence_dir / "sensors.json", sequence_dir.parent_path() / "sensors.json"}) {
    if (std::filesystem::is_regular_file(candidate, error)) return candidate;
  }
  throw InputError(sequence_dir.string() +
                   ": expected sensors.json (the radars' mounting) in the "
                   "sequence folder or its parent, found none");
}

RigRecording read_radarscenes_sequence(const std::filesystem::path& sequence_dir) {
  std::error_code error;
  if (!std::filesystem::is_directory(sequence_dir, error)) {
    throw InputError(sequence_dir.string() +
                     ": expected a RadarScenes sequence folder (radar_data.h5, "
                     "scenes.json), found none");
  }
  const std::filesystem::path scenes_file = sequence_dir / "scenes.json";
  const std::filesystem::path sensors_file = find_radarscenes_sensors(sequence_dir);
  const RadarScenesIndex index =
      parse_radarscenes_scenes(json::read_bytes(scenes_file), scenes_file.string());
  const auto sensors =
      parse_radarscenes_sensors(json::read_bytes(sensors_file), sensors_file.string());
  RadarScenesDetections detections;
  RadarScenesOdometry odometry;
  const std::filesystem::path h5 = sequence_dir / "radar_data.h5";
  read_radarscenes_tables(h5, detections, odometry);
  RigRecording rig = assemble_radarscenes(index, detections, odometry, sensors, h5.string());
  if (rig.name.empty()) rig.name = sequence_dir.filename().string();
  return rig;
}

std::unique_ptr<ScanSource> open_radarscenes(std::string_view spec, const SourceOptions& options) {
  const RadarScenesSpec parsed = parse_radarscenes_spec(spec);
  if (parsed.radar.empty()) {
    throw InputError(std::string(spec) +
                     ": expected one radar (radarscenes:SEQUENCE_DIR:radarN) "
                     "for a scan source, found the whole sequence (a rig: rave convert reads it)");
  }
  return make_rig_radar_source(spec, read_radarscenes_sequence(parsed.sequence), parsed.radar,
                               options);
}

}  // namespace rave::io
