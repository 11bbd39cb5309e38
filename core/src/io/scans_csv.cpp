// The canonical CSV reader.
#include <cmath>
#include <cstdio>
#include <string>

#include "rave/io/csv.hpp"
#include "rave/io/scan_source.hpp"
#include "rave/io/usable_detection.hpp"

namespace rave::io {

namespace {

class CsvScanSource final : public InMemoryScanSource {
 public:
  CsvScanSource(const std::filesystem::path& file, const SourceOptions& options)
      : InMemoryScanSource(file.string()) {
    CsvReader csv(file);
    parse(csv, options);
    std::filesystem::path truth_file = options.truth;
    if (truth_file.empty()) {
      const std::filesystem::path sibling = file.parent_path() / "truth.csv";
      if (file.filename() == "scans.csv" && std::filesystem::exists(sibling)) truth_file = sibling;
    }
    if (!truth_file.empty()) truth_ = read_truth_csv(truth_file);
  }

 private:
  void parse(CsvReader& csv, const SourceOptions& options) {
    const int c_stamp = csv.require("stamp");
    const int c_x = csv.require("x");
    const int c_y = csv.require("y");
    const int c_z = csv.require("z");
    const int c_doppler = csv.require("doppler");
    const int c_snr = csv.column("snr");
    const int c_label = csv.column("label");
    std::size_t skipped = 0;
    std::string first_skip;
    double last_stamp = -INFINITY;
    while (true) {
      try {
        if (!csv.next_row()) break;
        const double stamp = csv.finite_number(c_stamp);
        if (stamp < last_stamp) {
          throw CsvRowError(csv.where() +
                            "column 'stamp': expected a time >= " + std::to_string(last_stamp) +
                            " (scans in time order), found " + std::string(csv.field(c_stamp)));
        }
        const double x = csv.finite_number(c_x), y = csv.finite_number(c_y),
                     z = csv.finite_number(c_z), doppler = csv.finite_number(c_doppler);
        const double snr = c_snr >= 0 ? csv.finite_number(c_snr) : 0.0;
        int8_t label = -1;
        if (c_label >= 0) {
          const long l = csv.integer(c_label);
          if (l != 0 && l != 1) {
            throw CsvRowError(csv.where() + "column 'label': expected 0 or 1, found " +
                              std::string(csv.field(c_label)));
          }
          label = static_cast<int8_t>(l);
        }
        // Every value is finite already (finite_number): only the origin can fail here.
        if (!usable_detection(x, y, z, doppler, snr)) {
          throw CsvRowError(csv.where() +
                            "expected a detection away from the radar, found one at "
                            "the origin (x = y = z = 0), which has no direction");
        }
        if (scans_.empty() || scans_.back().stamp != stamp) {
          scans_.emplace_back();
          scans_.back().stamp = stamp;
        }
        Scan& s = scans_.back();
        s.x.push_back(x);
        s.y.push_back(y);
        s.z.push_back(z);
        s.doppler.push_back(doppler);
        if (c_snr >= 0) s.snr.push_back(snr);
        if (c_label >= 0) s.label.push_back(label);
        last_stamp = stamp;
      } catch (const CsvRowError& e) {
        if (!options.skip_bad_rows) throw;
        if (skipped == 0) first_skip = e.what();
        ++skipped;
      }
    }
    if (skipped > 0) {
      notes_.push_back(name_ + ": skipped " + std::to_string(skipped) +
                       " bad row(s); the first: " + first_skip);
    }
  }
};

}  // namespace

std::unique_ptr<ScanSource> open_scans_csv(const std::filesystem::path& file,
                                           const SourceOptions& options) {
  return std::make_unique<CsvScanSource>(file, options);
}

std::string format_truth_csv(const std::vector<TruthSample>& truth) {
  std::string text = "stamp,vx,vy,vz\n";
  char row[160];
  for (const TruthSample& t : truth) {
    std::snprintf(row, sizeof row, "%.6f,%.6f,%.6f,%.6f\n", t.stamp, t.velocity.x(), t.velocity.y(),
                  t.velocity.z());
    text += row;
  }
  return text;
}

std::vector<TruthSample> read_truth_csv(const std::filesystem::path& file) {
  CsvReader csv(file);
  const int c_stamp = csv.require("stamp");
  const int c_vx = csv.require("vx");
  const int c_vy = csv.require("vy");
  const int c_vz = csv.column("vz");
  std::vector<TruthSample> truth;
  while (csv.next_row()) {
    TruthSample t;
    t.stamp = csv.finite_number(c_stamp);
    if (!truth.empty() && !(t.stamp > truth.back().stamp)) {
      throw InputError(csv.where() + "column 'stamp': expected a time after " +
                       std::to_string(truth.back().stamp) + ", found " +
                       std::string(csv.field(c_stamp)));
    }
    t.velocity = {csv.finite_number(c_vx), csv.finite_number(c_vy),
                  c_vz >= 0 ? csv.finite_number(c_vz) : 0.0};
    truth.push_back(t);
  }
  if (truth.empty()) throw InputError(file.string() + ": no ground-truth rows after the header");
  return truth;
}

}  // namespace rave::io
