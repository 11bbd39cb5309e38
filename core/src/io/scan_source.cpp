#include "rave/io/scan_source.hpp"

#include <functional>
#include <utility>

#include "rave/error.hpp"
#include "rave/io/bin_source.hpp"
#include "rave/io/nuscenes.hpp"
#include "rave/io/radarscenes.hpp"
#include "rave/io/synthetic_source.hpp"
#ifdef RAVE_WITH_ROSBAG
#include "rave/io/bag_source.hpp"
#endif

namespace rave::io {

namespace {

using Opener =
    std::function<std::unique_ptr<ScanSource>(const std::filesystem::path&, const SourceOptions&)>;

// File extension -> reader. A new format adds one line here.
const std::vector<std::pair<std::string, Opener>>& readers() {
  static const std::vector<std::pair<std::string, Opener>> table = {
      {".csv", &open_scans_csv},
      {".bin", &open_radar_bin},
#ifdef RAVE_WITH_ROSBAG
      {".bag", &open_bag},
#else
      {".bag",
       [](const std::filesystem::path& file, const SourceOptions&) -> std::unique_ptr<ScanSource> {
         throw InputError(
             file.string() +
             ": expected a rave built with ROS bag support, found one "
             "configured with RAVE_WITH_ROSBAG=OFF (install librosbag-storage-dev "
             "libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev and reconfigure)");
       }},
#endif
  };
  return table;
}

std::string known_extensions() {
  std::string list;
  for (const auto& [extension, opener] : readers()) list += (list.empty() ? "" : ", ") + extension;
  return list;
}

}  // namespace

std::unique_ptr<ScanSource> open_source(const std::filesystem::path& path,
                                        const SourceOptions& options) {
  if (is_synthetic_spec(path.string())) return open_synthetic(path.string(), options);
  if (is_radarscenes_spec(path.string())) return open_radarscenes(path.string(), options);
  if (is_nuscenes_spec(path.string())) return open_nuscenes(path.string(), options);
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    if (std::filesystem::exists(path / "scans.csv"))
      return open_scans_csv(path / "scans.csv", options);
    if (is_radar_bin_folder(path)) return open_radar_bin(path, options);
    throw InputError(path.string() + ": a folder of scans must hold scans.csv or radar .bin files");
  }
  if (!std::filesystem::exists(path, error)) throw InputError(path.string() + ": no such file");
  const std::string extension = path.extension().string();
  for (const auto& [known, opener] : readers()) {
    if (extension == known) return opener(path, options);
  }
  throw InputError(path.string() + ": unknown scan format '" + extension + "', expected one of " +
                   known_extensions() +
                   ", a folder holding scans.csv or .bin files, synthetic:NAME, radarscenes:... or "
                   "nuscenes:...");
}

std::vector<Scan> read_all(ScanSource& source) {
  std::vector<Scan> scans;
  Scan scan;
  while (source.next(scan)) scans.push_back(std::move(scan));
  return scans;
}

}  // namespace rave::io
