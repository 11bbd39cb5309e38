// Rigs and the canonical layout they are written in (rave/io/rig.hpp).
#include "rave/io/rig.hpp"

#include <algorithm>
#include <cmath>

#include "rave/error.hpp"
#include "rave/io/atomic_file.hpp"
#include "rave/io/number_format.hpp"
#include "rave/io/nuscenes.hpp"
#include "rave/io/radarscenes.hpp"

namespace rave::io {

namespace {

void append_row(std::string& text, std::initializer_list<double> values) {
  bool first = true;
  for (double v : values) {
    if (!first) text += ',';
    append_shortest(text, v);
    first = false;
  }
  text += '\n';
}

class RigRadarSource final : public InMemoryScanSource {
 public:
  RigRadarSource(std::string name, RadarRecording radar) : InMemoryScanSource(std::move(name)) {
    scans_ = std::move(radar.scans);
    truth_ = std::move(radar.truth);
  }
};

void write_text(const std::filesystem::path& file, const std::string& text) {
  AtomicFile out(file);
  out.write(text);
  out.commit();
}

}  // namespace

Rig RigRecording::rig() const {
  Rig rig;
  rig.file = name;
  for (const RadarRecording& r : radars) rig.radars.push_back(r.mounting);
  return rig;
}

void interpolate_vehicle(const std::vector<VehicleSample>& vehicle, double stamp, double& v,
                         double& yaw_rate) {
  const auto after = std::lower_bound(vehicle.begin(), vehicle.end(), stamp,
                                      [](const VehicleSample& s, double t) { return s.stamp < t; });
  if (after == vehicle.begin() || after == vehicle.end()) {
    const VehicleSample& end = after == vehicle.begin() ? vehicle.front() : vehicle.back();
    v = end.v;
    yaw_rate = end.yaw_rate;
    return;
  }
  const VehicleSample& a = *(after - 1);
  const VehicleSample& b = *after;
  const double f = (stamp - a.stamp) / (b.stamp - a.stamp);
  v = a.v + f * (b.v - a.v);
  yaw_rate = a.yaw_rate + f * (b.yaw_rate - a.yaw_rate);
}

const RadarRecording& find_radar(const RigRecording& rig, std::string_view name) {
  std::string names;
  for (const RadarRecording& r : rig.radars) {
    if (r.mounting.name == name) return r;
    names += (names.empty() ? "" : ", ") + r.mounting.name;
  }
  throw InputError(rig.name + ": expected one of the radars " + names + ", found '" +
                   std::string(name) + "'");
}

std::unique_ptr<ScanSource> make_rig_radar_source(std::string_view spec, RigRecording rig,
                                                  std::string_view radar,
                                                  const SourceOptions& options) {
  const auto index = static_cast<std::size_t>(&find_radar(rig, radar) - rig.radars.data());
  RadarRecording recording = std::move(rig.radars[index]);
  if (!options.truth.empty()) recording.truth = read_truth_csv(options.truth);
  return std::make_unique<RigRadarSource>(std::string(spec), std::move(recording));
}

std::string format_scans_csv(const std::vector<Scan>& scans) {
  const bool snr =
      std::any_of(scans.begin(), scans.end(), [](const Scan& s) { return s.has_snr(); });
  const bool labels =
      std::any_of(scans.begin(), scans.end(), [](const Scan& s) { return s.has_labels(); });
  std::string text = "stamp,x,y,z,doppler";
  text += snr ? ",snr" : "";
  text += labels ? ",label\n" : "\n";
  for (const Scan& s : scans) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      append_row(text, {s.stamp, s.x[i], s.y[i], s.z[i], s.doppler[i]});
      text.pop_back();
      if (snr) {
        text += ',';
        append_shortest(text, s.has_snr() ? s.snr[i] : 0.0);
      }
      if (labels) {
        text += ',';
        // A detection without an annotation (label -1 in memory) is written as moving.
        text += s.has_labels() && s.label[i] == 1 ? '1' : '0';
      }
      text += '\n';
    }
  }
  return text;
}

std::string format_vehicle_csv(const std::vector<VehicleSample>& vehicle) {
  std::string text = "stamp,x,y,yaw,v,yaw_rate\n";
  for (const VehicleSample& s : vehicle)
    append_row(text, {s.stamp, s.x, s.y, s.yaw, s.v, s.yaw_rate});
  return text;
}

std::string format_imu_csv(const std::vector<ImuSample>& imu) {
  std::string text = "stamp,gyro_z,ax,ay\n";
  for (const ImuSample& s : imu) append_row(text, {s.stamp, s.gyro_z, s.ax, s.ay});
  return text;
}

void write_sequence(const std::vector<Scan>& scans, const std::vector<TruthSample>& truth,
                    const std::filesystem::path& dir) {
  make_output_folder(dir);
  write_text(dir / "scans.csv", format_scans_csv(scans));
  if (!truth.empty()) write_text(dir / "truth.csv", format_truth_csv(truth));
}

void write_rig(const RigRecording& rig, const std::filesystem::path& dir,
               std::string_view comment) {
  make_output_folder(dir);
  for (const RadarRecording& r : rig.radars)
    write_sequence(r.scans, r.truth, dir / r.mounting.name);
  if (!rig.vehicle.empty()) write_text(dir / "vehicle.csv", format_vehicle_csv(rig.vehicle));
  if (!rig.imu.empty()) write_text(dir / "imu.csv", format_imu_csv(rig.imu));
  // radars.toml last: a rig folder with it is complete.
  write_text(dir / "radars.toml", format_rig_toml(rig.rig(), comment));
}

bool is_rig_spec(std::string_view spec) {
  if (is_radarscenes_spec(spec)) return parse_radarscenes_spec(spec).radar.empty();
  if (is_nuscenes_spec(spec)) return parse_nuscenes_spec(spec).channel.empty();
  return false;
}

RigRecording read_rig(std::string_view spec) {
  if (is_radarscenes_spec(spec))
    return read_radarscenes_sequence(parse_radarscenes_spec(spec).sequence);
  if (is_nuscenes_spec(spec)) {
    const NuScenesSpec parsed = parse_nuscenes_spec(spec);
    return read_nuscenes_scene(parsed.dataroot, parsed.scene);
  }
  throw InputError(std::string(spec) +
                   ": expected a rig (radarscenes:SEQUENCE_DIR or "
                   "nuscenes:DATAROOT:SCENE), found another source");
}

}  // namespace rave::io
