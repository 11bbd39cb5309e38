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

// Every consumer of a sequence (estimate, experiment, convert, a rig) needs at least one scan. A
// header-only CSV, a bag topic without messages or rows that --skip-bad-rows all dropped would
// otherwise give an empty result with exit status 0; this refuses them where they are read, once
// for every format.
class NonEmptySource final : public ScanSource {
 public:
  explicit NonEmptySource(std::unique_ptr<ScanSource> source) : source_(std::move(source)) {}

  bool next(Scan& scan) override {
    if (source_->next(scan)) {
      delivered_ = true;
      return true;
    }
    if (!delivered_) {
      std::string why;
      for (const std::string& note : source_->notes()) why += "; " + note;
      throw InputError(source_->name() + ": expected at least one scan, found none" + why);
    }
    return false;
  }
  const std::vector<TruthSample>* truth() const override { return source_->truth(); }
  std::vector<std::string> notes() const override { return source_->notes(); }
  std::string name() const override { return source_->name(); }

 private:
  std::unique_ptr<ScanSource> source_;
  bool delivered_ = false;
};

std::unique_ptr<ScanSource> open_reader(const std::filesystem::path& path,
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

}  // namespace

std::unique_ptr<ScanSource> open_source(const std::filesystem::path& path,
                                        const SourceOptions& options) {
  return std::make_unique<NonEmptySource>(open_reader(path, options));
}

std::vector<Scan> read_all(ScanSource& source) {
  std::vector<Scan> scans;
  Scan scan;
  while (source.next(scan)) scans.push_back(std::move(scan));
  return scans;
}

}  // namespace rave::io
