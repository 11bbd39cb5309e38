// rave convert: any source rave reads, written in the canonical layout.
#include <cstdio>

#include "args.hpp"
#include "rave/io/rig.hpp"
#include "rave/io/scan_source.hpp"

namespace rave::cli {

namespace {
constexpr const char* kConvertUsage =
    "usage: rave convert SOURCE --out DIR [options]\n"
    "\n"
    "Writes SOURCE in the canonical layout, so that it can be inspected, shared or cut:\n"
    "  one radar:  DIR/scans.csv (stamp,x,y,z,doppler[,snr][,label]) and DIR/truth.csv\n"
    "  a rig:      DIR/<radar>/{scans,truth}.csv, DIR/radars.toml, DIR/vehicle.csv and\n"
    "              DIR/imu.csv (when the data set has an IMU)\n"
    "Scan, vehicle and IMU numbers are written in the shortest form that reads back to the\n"
    "same value, truth with 6 decimals. Each file appears only when it is complete.\n"
    "\n"
    "SOURCE is anything --scans of rave estimate accepts:\n"
    "  radarscenes:SEQUENCE_DIR:radarN        one RadarScenes radar\n"
    "  radarscenes:SEQUENCE_DIR               the whole sequence as a rig\n"
    "  nuscenes:DATAROOT:SCENE:RADAR_FRONT    one nuScenes radar (or front, left, ...)\n"
    "  nuscenes:DATAROOT:SCENE                the whole scene as a rig\n"
    "  a canonical .csv, a ROS 1 .bag, a .bin file or folder, synthetic:NAME\n"
    "\n"
    "  --out DIR          the folder to write (created when missing)\n"
    "  --topic T          topic with the radar scans (bag files)\n"
    "  --fields PRESET    field mapping preset (bag files)\n"
    "  --truth-topic T    ground-truth topic (bag files)\n"
    "  --skip-bad-rows    drop bad detections instead of stopping\n"
    "  --quiet            no summary on stderr\n";

// A one-radar source: its scans and its truth.
std::size_t convert_radar(const std::string& spec, const io::SourceOptions& options,
                          const std::string& out, bool quiet) {
  const auto source = io::open_source(spec, options);
  const std::vector<Scan> scans = io::read_all(*source);
  const std::vector<TruthSample> none;
  const std::vector<TruthSample>& truth = source->truth() ? *source->truth() : none;
  io::write_sequence(scans, truth, out);
  if (!quiet) {
    for (const std::string& note : source->notes())
      std::fprintf(stderr, "rave convert: %s\n", note.c_str());
  }
  std::size_t detections = 0;
  for (const Scan& s : scans) detections += s.size();
  if (!quiet) {
    std::fprintf(stderr, "rave convert: %zu scans, %zu detections, %zu truth rows -> %s\n",
                 scans.size(), detections, truth.size(), out.c_str());
  }
  return scans.size();
}

void convert_rig(const std::string& spec, const std::string& out, bool quiet) {
  const io::RigRecording rig = io::read_rig(spec);
  io::write_rig(rig, out, "Converted by rave convert from " + spec);
  if (quiet) return;
  for (const io::RadarRecording& r : rig.radars) {
    std::size_t detections = 0;
    for (const Scan& s : r.scans) detections += s.size();
    std::fprintf(stderr, "rave convert: %s: %zu scans, %zu detections, %zu truth rows\n",
                 r.mounting.name.c_str(), r.scans.size(), detections, r.truth.size());
  }
  std::fprintf(stderr, "rave convert: %s: %zu radars, %zu vehicle rows, %zu IMU rows -> %s\n",
               rig.name.c_str(), rig.radars.size(), rig.vehicle.size(), rig.imu.size(),
               out.c_str());
}

}  // namespace

int run_convert(int argc, char** argv) {
  const Args args(argc, argv, 2, {"--out", "--topic", "--fields", "--truth-topic"},
                  {"--skip-bad-rows", "--quiet"});
  if (args.print_help(kConvertUsage)) return 0;
  if (args.positional().size() != 1) throw UsageError("expected one SOURCE");
  const std::string spec = args.positional()[0];
  const std::string out = args.require("--out");
  if (io::is_rig_spec(spec)) {
    convert_rig(spec, out, args.flag("--quiet"));
    return 0;
  }
  io::SourceOptions options;
  options.skip_bad_rows = args.flag("--skip-bad-rows");
  options.topic = args.value("--topic");
  options.fields = args.value("--fields");
  options.truth_topic = args.value("--truth-topic");
  convert_radar(spec, options, out, args.flag("--quiet"));
  return 0;
}

}  // namespace rave::cli
