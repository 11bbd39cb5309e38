// Named synthetic scenarios as a ScanSource (rave/io/synthetic_source.hpp).
#include "rave/io/synthetic_source.hpp"

#include <charconv>
#include <cmath>
#include <functional>

#include "rave/error.hpp"
#include "rave/sdk/random.hpp"

namespace rave::io {

namespace {

struct Scenario {
  std::string name;
  int dimensions = 3;
  double rate_hz = 10.0;
  uint32_t scans = 300;
  uint32_t min_detections = 50, max_detections = 200;
  double noise = 0.05;
  double outliers = 0.2;
  // Outlier fraction in the scans where the coherent mover dominates (crowd), else = outliers.
  double dominant_outliers = -1.0;
  synthetic::OutlierModel model = synthetic::OutlierModel::random_doppler;
  double max_outlier_doppler = 10.0;
  double min_range = 1.0, max_range = 50.0, max_azimuth_deg = 60.0, max_elevation_deg = 20.0;
  bool snr = true;
  std::function<Eigen::Vector3d(double)> velocity;  // radar velocity at time t
  Eigen::Vector3d mover{0.0, 0.0, 0.0};
};

const std::vector<Scenario>& scenarios() {
  using std::sin;
  static const std::vector<Scenario> table = [] {
    std::vector<Scenario> s(4);
    s[0].name = "handheld_indoor_3d";
    s[0].rate_hz = 10.0;
    s[0].scans = 300;
    s[0].min_detections = 40, s[0].max_detections = 150;
    s[0].noise = 0.03;
    s[0].outliers = 0.2;
    s[0].max_outlier_doppler = 3.0;
    s[0].min_range = 0.3, s[0].max_range = 12.0, s[0].max_azimuth_deg = 60.0, s[0].max_elevation_deg = 40.0;
    s[0].velocity = [](double t) {
      return Eigen::Vector3d(0.8 + 0.5 * sin(0.6 * t), 0.4 * sin(0.9 * t + 1.0), 0.15 * sin(1.7 * t));
    };

    s[1].name = "vehicle_urban_3d";
    s[1].rate_hz = 20.0;
    s[1].scans = 400;
    s[1].min_detections = 100, s[1].max_detections = 300;
    s[1].noise = 0.08;
    s[1].outliers = 0.3;
    s[1].max_outlier_doppler = 20.0;
    s[1].min_range = 1.0, s[1].max_range = 80.0, s[1].max_azimuth_deg = 70.0, s[1].max_elevation_deg = 15.0;
    s[1].velocity = [](double t) {
      return Eigen::Vector3d(9.0 + 4.0 * sin(0.15 * t), 0.6 * sin(0.4 * t), 0.1 * sin(1.1 * t));
    };

    s[2].name = "crowd_mover_3d";
    s[2].rate_hz = 10.0;
    s[2].scans = 300;
    s[2].min_detections = 60, s[2].max_detections = 200;
    s[2].noise = 0.04;
    s[2].outliers = 0.3;
    s[2].dominant_outliers = 0.6;
    s[2].model = synthetic::OutlierModel::coherent_mover;
    s[2].mover = {-1.8, 1.0, 0.0};
    s[2].min_range = 0.5, s[2].max_range = 20.0, s[2].max_azimuth_deg = 60.0, s[2].max_elevation_deg = 25.0;
    s[2].velocity = [](double t) {
      return Eigen::Vector3d(1.0 + 0.3 * sin(0.5 * t), 0.2 * sin(0.7 * t), 0.05 * sin(1.3 * t));
    };

    s[3].name = "automotive_2d";
    s[3].dimensions = 2;
    s[3].rate_hz = 13.0;
    s[3].scans = 400;
    s[3].min_detections = 30, s[3].max_detections = 250;
    s[3].noise = 0.1;
    s[3].outliers = 0.35;
    s[3].max_outlier_doppler = 25.0;
    s[3].min_range = 1.0, s[3].max_range = 100.0, s[3].max_azimuth_deg = 75.0, s[3].max_elevation_deg = 0.0;
    s[3].snr = false;
    s[3].velocity = [](double t) {
      return Eigen::Vector3d(12.0 + 5.0 * sin(0.1 * t), 1.2 * sin(0.3 * t), 0.0);
    };
    return s;
  }();
  return table;
}

const Scenario& scenario(const std::string& name, std::string_view spec) {
  for (const Scenario& s : scenarios()) {
    if (s.name == name) return s;
  }
  std::string names;
  for (const Scenario& s : scenarios()) names += (names.empty() ? "" : ", ") + s.name;
  throw InputError(std::string(spec) + ": unknown synthetic scenario '" + name + "', expected one of " + names);
}

template <class T>
T parse_number(std::string_view spec, std::string_view key, std::string_view text) {
  T value{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) {
    throw InputError(std::string(spec) + ": key '" + std::string(key) + "': expected a number, found '" +
                     std::string(text) + "'");
  }
  return value;
}

class SyntheticScanSource final : public ScanSource {
 public:
  SyntheticScanSource(std::string_view spec) : name_(spec), sequence_(parse_synthetic_spec(spec)) {
    count_ = synthetic_scan_count(sequence_);
    truth_.reserve(count_);
    for (uint32_t k = 0; k < count_; ++k) {
      double stamp = 0.0;
      const synthetic::ScanSpec s = synthetic_scan_spec(sequence_, k, stamp);
      truth_.push_back({stamp, s.velocity});
      if (s.dimensions == 2) truth_.back().velocity.z() = 0.0;
    }
  }

  bool next(Scan& scan) override {
    if (cursor_ >= count_) return false;
    double stamp = 0.0;
    synthetic::LabeledScan labeled = synthetic::make_scan(synthetic_scan_spec(sequence_, cursor_, stamp));
    scan = std::move(labeled.scan);
    scan.stamp = stamp;
    ++cursor_;
    return true;
  }
  const std::vector<TruthSample>* truth() const override { return &truth_; }
  std::string name() const override { return name_; }

 private:
  std::string name_;
  SyntheticSequence sequence_;
  uint32_t count_ = 0;
  uint32_t cursor_ = 0;
  std::vector<TruthSample> truth_;
};

}  // namespace

const std::vector<std::string>& synthetic_scenario_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Scenario& s : scenarios()) n.push_back(s.name);
    return n;
  }();
  return names;
}

bool is_synthetic_spec(std::string_view path) { return path.rfind("synthetic:", 0) == 0; }

SyntheticSequence parse_synthetic_spec(std::string_view spec) {
  if (!is_synthetic_spec(spec)) {
    throw InputError(std::string(spec) + ": expected synthetic:NAME[:key=value,...]");
  }
  std::string_view rest = spec.substr(10);
  const std::size_t colon = rest.find(':');
  SyntheticSequence sequence;
  sequence.scenario = std::string(rest.substr(0, colon));
  scenario(sequence.scenario, spec);  // validates the name
  if (colon == std::string_view::npos) return sequence;
  std::string_view keys = rest.substr(colon + 1);
  while (!keys.empty()) {
    const std::size_t comma = keys.find(',');
    const std::string_view item = keys.substr(0, comma);
    keys = comma == std::string_view::npos ? std::string_view() : keys.substr(comma + 1);
    const std::size_t equals = item.find('=');
    if (equals == std::string_view::npos) {
      throw InputError(std::string(spec) + ": expected key=value, found '" + std::string(item) + "'");
    }
    const std::string_view key = item.substr(0, equals), value = item.substr(equals + 1);
    if (key == "seed") {
      sequence.seed = parse_number<uint64_t>(spec, key, value);
    } else if (key == "scans") {
      sequence.scans = parse_number<uint32_t>(spec, key, value);
      if (sequence.scans == 0) throw InputError(std::string(spec) + ": key 'scans': expected >= 1, found 0");
    } else if (key == "detections") {
      sequence.detections = parse_number<uint32_t>(spec, key, value);
      if (sequence.detections < 4) {
        throw InputError(std::string(spec) + ": key 'detections': expected >= 4, found " + std::string(value));
      }
    } else if (key == "outliers") {
      sequence.outliers = parse_number<double>(spec, key, value);
      if (!(sequence.outliers >= 0.0 && sequence.outliers < 1.0)) {
        throw InputError(std::string(spec) + ": key 'outliers': expected a fraction in [0, 1), found " +
                         std::string(value));
      }
    } else {
      throw InputError(std::string(spec) + ": unknown key '" + std::string(key) +
                       "', expected seed, scans, detections or outliers");
    }
  }
  return sequence;
}

uint32_t synthetic_scan_count(const SyntheticSequence& sequence) {
  return sequence.scans != 0 ? sequence.scans : scenario(sequence.scenario, sequence.scenario).scans;
}

synthetic::ScanSpec synthetic_scan_spec(const SyntheticSequence& sequence, uint32_t k, double& stamp) {
  const Scenario& s = scenario(sequence.scenario, sequence.scenario);
  stamp = static_cast<double>(k) / s.rate_hz;
  synthetic::ScanSpec spec;
  spec.seed = sdk::derive_seed(sequence.seed, k);
  sdk::SplitMix64 rng(sdk::derive_seed(~sequence.seed, k));
  spec.detections = sequence.detections != 0
                        ? sequence.detections
                        : s.min_detections + static_cast<uint32_t>(rng.uniform() * (s.max_detections - s.min_detections + 1));
  spec.dimensions = s.dimensions;
  spec.velocity = s.velocity(stamp);
  spec.doppler_noise = s.noise;
  const bool dominated = s.dominant_outliers >= 0.0 && k % 100 >= 75;
  spec.outlier_fraction = sequence.outliers >= 0.0 ? sequence.outliers : dominated ? s.dominant_outliers : s.outliers;
  spec.outlier_model = s.model;
  spec.max_outlier_doppler = s.max_outlier_doppler;
  spec.mover_velocity = s.mover;
  spec.min_range = s.min_range;
  spec.max_range = s.max_range;
  spec.max_azimuth_deg = s.max_azimuth_deg;
  spec.max_elevation_deg = s.max_elevation_deg;
  spec.with_snr = s.snr;
  return spec;
}

std::unique_ptr<ScanSource> open_synthetic(std::string_view spec, const SourceOptions& /*options*/) {
  return std::make_unique<SyntheticScanSource>(spec);
}

}  // namespace rave::io
