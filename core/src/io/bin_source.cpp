// The View-of-Delft / KITTI-style radar .bin reader (rave/io/bin_source.hpp).
#include "rave/io/bin_source.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>

#include "rave/error.hpp"
#include "rave/io/number_parse.hpp"
#include "rave/io/usable_detection.hpp"
#include "rave/sdk/doppler.hpp"

namespace rave::io {

namespace {

static_assert(std::endian::native == std::endian::little,
              "the .bin reader reads little-endian float32 in place");

constexpr std::size_t kColumns = 7;
constexpr std::size_t kRowBytes = kColumns * sizeof(float);
constexpr double kDefaultRateHz = 10.0;

std::vector<float> read_floats(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open the file");
  in.seekg(0, std::ios::end);
  const auto bytes = static_cast<std::size_t>(in.tellg());
  in.seekg(0);
  if (bytes % kRowBytes != 0) {
    throw InputError(file.string() +
                     ": expected N x 7 float32 (x, y, z, RCS, v_r, v_r_compensated, "
                     "time), a multiple of 28 bytes, found " +
                     std::to_string(bytes) + " bytes");
  }
  std::vector<float> values(bytes / sizeof(float));
  in.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(bytes));
  if (!in)
    throw InputError(file.string() + ": read failed after " + std::to_string(in.gcount()) +
                     " bytes");
  return values;
}

std::vector<double> read_timestamps(const std::filesystem::path& file, std::size_t expected) {
  std::ifstream in(file);
  std::vector<double> stamps;
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const std::size_t last = line.find_last_not_of(" \t\r");
    const std::optional<double> stamp =
        parse_number<double>(std::string_view(line).substr(first, last + 1 - first));
    if (!stamp || !std::isfinite(*stamp)) {
      throw InputError(file.string() + ":" + std::to_string(number) +
                       ": expected a stamp in seconds, found '" + line + "'");
    }
    const double t = *stamp;
    if (!stamps.empty() && !(t > stamps.back())) {
      throw InputError(file.string() + ":" + std::to_string(number) + ": expected a stamp after " +
                       std::to_string(stamps.back()) + ", found " + line);
    }
    stamps.push_back(t);
  }
  if (stamps.size() != expected) {
    throw InputError(file.string() + ": expected one stamp per .bin file (" +
                     std::to_string(expected) + "), found " + std::to_string(stamps.size()));
  }
  return stamps;
}

class BinScanSource final : public InMemoryScanSource {
 public:
  BinScanSource(const std::filesystem::path& path, const SourceOptions& options)
      : InMemoryScanSource(path.string()) {
    const std::vector<std::filesystem::path> files = bin_files(path);
    const std::vector<double> stamps = scan_stamps(path, files);
    std::size_t dropped = 0, no_truth = 0;
    for (std::size_t k = 0; k < files.size(); ++k) {
      std::vector<double> ego;  // v_r - v_r_compensated per kept point
      Scan scan = read_scan(files[k], stamps[k], options, ego, dropped);
      if (options.truth.empty()) {
        if (auto t = fit_ego_velocity(scan, ego)) {
          truth_.push_back({scan.stamp, *t});
        } else {
          ++no_truth;
        }
      }
      scans_.push_back(std::move(scan));
    }
    if (!options.truth.empty()) {
      truth_ = read_truth_csv(options.truth);
    } else {
      notes_.push_back(
          name_ + ": ground truth from v_r - v_r_compensated (least squares per scan)" +
          (no_truth > 0 ? "; " + std::to_string(no_truth) + " scan(s) without enough points" : ""));
    }
    if (dropped > 0) {
      notes_.push_back(name_ + ": skipped " + std::to_string(dropped) + " bad point(s)");
    }
  }

 private:
  // The .bin files of a folder in name order, or the one file `path`.
  std::vector<std::filesystem::path> bin_files(const std::filesystem::path& path) const {
    std::vector<std::filesystem::path> files;
    std::error_code error;
    if (std::filesystem::is_directory(path, error)) {
      for (const auto& entry : std::filesystem::directory_iterator(path)) {
        if (entry.is_regular_file() && entry.path().extension() == ".bin")
          files.push_back(entry.path());
      }
      std::sort(files.begin(), files.end());
      if (files.empty())
        throw InputError(name_ + ": expected .bin files in the folder, found none");
    } else {
      files.push_back(path);
    }
    return files;
  }

  // One stamp per file: from a timestamps.txt in the folder or the one above, else k / 10 Hz.
  std::vector<double> scan_stamps(const std::filesystem::path& path,
                                  const std::vector<std::filesystem::path>& files) {
    std::vector<double> stamps;
    std::error_code error;
    const std::filesystem::path folder =
        std::filesystem::is_directory(path, error) ? path : path.parent_path();
    for (const auto& candidate :
         {folder / "timestamps.txt", folder.parent_path() / "timestamps.txt"}) {
      if (files.size() > 1 && std::filesystem::exists(candidate, error)) {
        stamps = read_timestamps(candidate, files.size());
        notes_.push_back(name_ + ": stamps from " + candidate.string());
        break;
      }
    }
    if (stamps.empty()) {
      for (std::size_t k = 0; k < files.size(); ++k)
        stamps.push_back(static_cast<double>(k) / kDefaultRateHz);
      if (files.size() > 1) {
        notes_.push_back(name_ + ": no timestamps.txt; scan k has stamp k / 10 Hz");
      }
    }
    return stamps;
  }

  // The usable points of one .bin file; `ego` gets v_r - v_r_compensated per kept point, bad
  // points are refused or (skip_bad_rows) counted in `dropped`.
  static Scan read_scan(const std::filesystem::path& file, double stamp,
                        const SourceOptions& options, std::vector<double>& ego,
                        std::size_t& dropped) {
    const std::vector<float> v = read_floats(file);
    Scan scan;
    scan.stamp = stamp;
    const std::size_t n = v.size() / kColumns;
    scan.reserve(n);
    ego.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const float* row = &v[i * kColumns];
      const double x = row[0], y = row[1], z = row[2], v_r = row[4], v_comp = row[5];
      if (!usable_detection(x, y, z, v_r)) {
        if (!options.skip_bad_rows) {
          throw InputError(file.string() + ": point " + std::to_string(i) +
                           ": expected finite x, y, z, v_r away from the origin, found (" +
                           std::to_string(x) + ", " + std::to_string(y) + ", " + std::to_string(z) +
                           ", " + std::to_string(v_r) + ")");
        }
        ++dropped;
        continue;
      }
      scan.x.push_back(x);
      scan.y.push_back(y);
      scan.z.push_back(z);
      scan.doppler.push_back(v_r);
      ego.push_back(std::isfinite(v_comp) ? v_r - v_comp : NAN);
    }
    return scan;
  }

  // Least squares of ego_i = -(p_i/|p_i|) . v over the scan's points.
  static std::optional<Eigen::Vector3d> fit_ego_velocity(const Scan& scan,
                                                         const std::vector<double>& ego) {
    const bool planar =
        std::all_of(scan.z.begin(), scan.z.end(), [](double z) { return z == 0.0; });
    const int dims = planar ? 2 : 3;
    Eigen::Matrix3d hth = Eigen::Matrix3d::Zero();
    Eigen::Vector3d hte = Eigen::Vector3d::Zero();
    std::size_t used = 0;
    for (std::size_t i = 0; i < scan.size(); ++i) {
      if (!std::isfinite(ego[i])) continue;
      Eigen::Vector3d h(scan.x[i], scan.y[i], scan.z[i]);
      h = -h.normalized();
      hth.noalias() += h * h.transpose();
      hte += h * ego[i];
      ++used;
    }
    if (used < static_cast<std::size_t>(dims) + 1) return std::nullopt;
    const sdk::EigenvalueRange range = sdk::eigenvalue_range(hth, dims);
    if (!(range.min > 0.0) || range.max / range.min > 1e4) return std::nullopt;
    return sdk::solve_positive_definite(hth, hte, dims);
  }
};

}  // namespace

bool is_radar_bin_folder(const std::filesystem::path& folder) {
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
    if (entry.path().extension() == ".bin") return true;
  }
  return false;
}

std::unique_ptr<ScanSource> open_radar_bin(const std::filesystem::path& path,
                                           const SourceOptions& options) {
  return std::make_unique<BinScanSource>(path, options);
}

}  // namespace rave::io
