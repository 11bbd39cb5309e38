// Named synthetic scenarios as a ScanSource (rave/io/synthetic_source.hpp).
#include "rave/io/synthetic_source.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <type_traits>

#include "rave/error.hpp"
#include "rave/io/number_parse.hpp"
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
    s[0].min_range = 0.3, s[0].max_range = 12.0, s[0].max_azimuth_deg = 60.0,
    s[0].max_elevation_deg = 40.0;
    s[0].velocity = [](double t) {
      return Eigen::Vector3d(0.8 + 0.5 * sin(0.6 * t), 0.4 * sin(0.9 * t + 1.0),
                             0.15 * sin(1.7 * t));
    };

    s[1].name = "vehicle_urban_3d";
    s[1].rate_hz = 20.0;
    s[1].scans = 400;
    s[1].min_detections = 100, s[1].max_detections = 300;
    s[1].noise = 0.08;
    s[1].outliers = 0.3;
    s[1].max_outlier_doppler = 20.0;
    s[1].min_range = 1.0, s[1].max_range = 80.0, s[1].max_azimuth_deg = 70.0,
    s[1].max_elevation_deg = 15.0;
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
    s[2].min_range = 0.5, s[2].max_range = 20.0, s[2].max_azimuth_deg = 60.0,
    s[2].max_elevation_deg = 25.0;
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
    s[3].min_range = 1.0, s[3].max_range = 100.0, s[3].max_azimuth_deg = 75.0,
    s[3].max_elevation_deg = 0.0;
    s[3].snr = false;
    s[3].velocity = [](double t) {
      return Eigen::Vector3d(12.0 + 5.0 * sin(0.1 * t), 1.2 * sin(0.3 * t), 0.0);
    };
    return s;
  }();
  return table;
}

// --- The hard scenarios: scenes with angular noise, ghosts, movers and captured scans ----------
//
// One row per scenario; docs/estimators.md ("Hard scenarios") shows the same table. The radar's
// motion is a sequence of legs: each leg has a target speed (or a stop) drawn from the seed, and
// the speed moves to it along a smoothstep whose duration follows from the acceleration, so the
// velocity is smooth (continuous acceleration) and a temporal tracker has honest motion to follow.

struct Motion {
  double leg_s = 5.0;  // duration of one leg
  double min_speed = 0.0, max_speed = 1.0;
  double stop_probability = 0.0;  // a leg with speed 0
  double acceleration = 1.0;      // of the speed changes [m/s^2] (smoothstep peak: 1.5x)
  double heading_sway = 0.3;      // amplitude of the heading's swing [rad]
  double heading_rate = 0.3;      // its angular frequency [rad/s]
  double bob_amplitude = 0.0;     // vertical velocity oscillation [m/s] at full speed
  double bob_hz = 0.0;
};

struct Clutter {
  double ghost_fraction = 0.1;
  double max_ghost_doppler = 5.0;
  uint32_t min_movers = 0, max_movers = 2;   // ordinary movers per scan
  double min_share = 0.03, max_share = 0.1;  // each one's fraction of the detections
  double min_mover_speed = 0.5, max_mover_speed = 2.0;
};

// In blocks of `block` scans, with `probability` one episode of 1..max_length consecutive scans
// where one coherent mover holds min_share..max_share of the detections (the captured scans).
struct Capture {
  uint32_t block = 40;
  double probability = 0.5;
  uint32_t max_length = 2;
  double min_share = 0.55, max_share = 0.7;
  double min_speed = 1.0, max_speed = 2.0;
};

struct SceneScenario {
  const char* name;
  int dimensions;
  double rate_hz;
  uint32_t scans;
  uint32_t min_detections, max_detections;
  double doppler_noise, azimuth_noise_deg, elevation_noise_deg;
  double min_range, max_range, max_azimuth_deg, max_elevation_deg;
  bool snr;
  Motion motion;
  Clutter clutter;
  Capture capture;
};

// clang-format off
const SceneScenario kSceneScenarios[] = {
  // A handheld sensor walked indoors: starts and stops, turns, step bob; multipath ghosts and
  // people walking by (now and then one passes right in front and fills the view).
  {.name = "hard_handheld_3d", .dimensions = 3, .rate_hz = 10.0, .scans = 600,
   .min_detections = 60, .max_detections = 200,
   .doppler_noise = 0.03, .azimuth_noise_deg = 2.0, .elevation_noise_deg = 3.0,
   .min_range = 0.3, .max_range = 10.0, .max_azimuth_deg = 60.0, .max_elevation_deg = 30.0,
   .snr = true,
   .motion = {.leg_s = 4.0, .min_speed = 0.4, .max_speed = 1.5, .stop_probability = 0.25,
              .acceleration = 1.0, .heading_sway = 0.5, .heading_rate = 0.4,
              .bob_amplitude = 0.08, .bob_hz = 1.8},
   .clutter = {.ghost_fraction = 0.1, .max_ghost_doppler = 3.0, .min_movers = 0, .max_movers = 2,
               .min_share = 0.03, .max_share = 0.12, .min_mover_speed = 0.6, .max_mover_speed = 1.6},
   .capture = {.block = 50, .probability = 0.6, .max_length = 2, .min_share = 0.55,
               .max_share = 0.7, .min_speed = 0.8, .max_speed = 1.6}},
  // A car in urban traffic, up to 15 m/s with stops at lights, a planar motion seen by a radar
  // with a narrow elevation field (vz is poorly observed); other cars, and now and then a truck
  // alongside that fills the view.
  {.name = "hard_vehicle_3d", .dimensions = 3, .rate_hz = 10.0, .scans = 600,
   .min_detections = 100, .max_detections = 300,
   .doppler_noise = 0.1, .azimuth_noise_deg = 1.0, .elevation_noise_deg = 1.0,
   .min_range = 1.0, .max_range = 80.0, .max_azimuth_deg = 60.0, .max_elevation_deg = 5.0,
   .snr = true,
   .motion = {.leg_s = 6.0, .min_speed = 4.0, .max_speed = 15.0, .stop_probability = 0.1,
              .acceleration = 2.0, .heading_sway = 0.05, .heading_rate = 0.5,
              .bob_amplitude = 0.05, .bob_hz = 1.2},
   .clutter = {.ghost_fraction = 0.08, .max_ghost_doppler = 20.0, .min_movers = 1, .max_movers = 4,
               .min_share = 0.03, .max_share = 0.1, .min_mover_speed = 3.0, .max_mover_speed = 15.0},
   .capture = {.block = 50, .probability = 0.6, .max_length = 3, .min_share = 0.55,
               .max_share = 0.7, .min_speed = 4.0, .max_speed = 12.0}},
  // A slow platform in a crowd: many people moving, often several at once; in a few percent of
  // the scans a group walking together holds most of the detections.
  {.name = "hard_crowd_3d", .dimensions = 3, .rate_hz = 10.0, .scans = 450,
   .min_detections = 80, .max_detections = 250,
   .doppler_noise = 0.05, .azimuth_noise_deg = 2.0, .elevation_noise_deg = 2.5,
   .min_range = 0.5, .max_range = 20.0, .max_azimuth_deg = 60.0, .max_elevation_deg = 25.0,
   .snr = true,
   .motion = {.leg_s = 5.0, .min_speed = 0.3, .max_speed = 1.3, .stop_probability = 0.15,
              .acceleration = 0.8, .heading_sway = 0.3, .heading_rate = 0.3,
              .bob_amplitude = 0.03, .bob_hz = 1.5},
   .clutter = {.ghost_fraction = 0.08, .max_ghost_doppler = 3.0, .min_movers = 2, .max_movers = 6,
               .min_share = 0.03, .max_share = 0.08, .min_mover_speed = 0.8, .max_mover_speed = 1.8},
   .capture = {.block = 40, .probability = 0.8, .max_length = 3, .min_share = 0.55,
               .max_share = 0.7, .min_speed = 1.0, .max_speed = 1.8}},
  // A 2-D automotive radar (z = 0, no SNR), up to 15 m/s, Doppler noise 0.15 m/s, oncoming and
  // crossing cars, and now and then a bus alongside.
  {.name = "hard_automotive_2d", .dimensions = 2, .rate_hz = 13.0, .scans = 500,
   .min_detections = 40, .max_detections = 150,
   .doppler_noise = 0.15, .azimuth_noise_deg = 1.5, .elevation_noise_deg = 0.0,
   .min_range = 1.0, .max_range = 100.0, .max_azimuth_deg = 75.0, .max_elevation_deg = 0.0,
   .snr = false,
   .motion = {.leg_s = 6.0, .min_speed = 3.0, .max_speed = 15.0, .stop_probability = 0.1,
              .acceleration = 2.5, .heading_sway = 0.08, .heading_rate = 0.4},
   .clutter = {.ghost_fraction = 0.1, .max_ghost_doppler = 25.0, .min_movers = 1, .max_movers = 3,
               .min_share = 0.03, .max_share = 0.1, .min_mover_speed = 3.0, .max_mover_speed = 15.0},
   .capture = {.block = 50, .probability = 0.6, .max_length = 3, .min_share = 0.55,
               .max_share = 0.7, .min_speed = 4.0, .max_speed = 12.0}},
};
// clang-format on

const SceneScenario* find_scene_scenario(std::string_view name) {
  for (const SceneScenario& s : kSceneScenarios) {
    if (name == s.name) return &s;
  }
  return nullptr;
}

// Streams of the sequence seed, one per use, so that changing one draw leaves the others alone.
enum Stream : uint64_t {
  kLegStream = 0x1e65,
  kPhaseStream = 0x9a5e,
  kMoverStream = 0x30e5,
  kCaptureStream = 0xca97,
  kCountStream = 0xc0f7
};

double leg_target(const Motion& m, uint64_t seed, int64_t leg) {
  if (leg < 0) return 0.0;  // every sequence starts at rest
  sdk::SplitMix64 rng(sdk::derive_seed(seed ^ kLegStream, static_cast<uint64_t>(leg)));
  const bool stop = rng.uniform() < m.stop_probability;
  const double speed = rng.uniform(m.min_speed, m.max_speed);
  return stop ? 0.0 : speed;
}

double smooth_speed(const Motion& m, uint64_t seed, double t) {
  const auto leg = static_cast<int64_t>(std::floor(t / m.leg_s));
  const double from = leg_target(m, seed, leg - 1), to = leg_target(m, seed, leg);
  const double ramp = std::min(m.leg_s, std::max(0.2, 1.5 * std::abs(to - from) / m.acceleration));
  const double u = std::min(1.0, (t - static_cast<double>(leg) * m.leg_s) / ramp);
  return from + (to - from) * u * u * (3.0 - 2.0 * u);  // smoothstep: zero acceleration at ends
}

Eigen::Vector3d scene_velocity(const SceneScenario& s, uint64_t seed, double t) {
  const Motion& m = s.motion;
  sdk::SplitMix64 phases(seed ^ kPhaseStream);
  const double p1 = phases.uniform(0.0, 6.283185307179586),
               p2 = phases.uniform(0.0, 6.283185307179586);
  const double speed = smooth_speed(m, seed, t);
  const double heading = m.heading_sway * (std::sin(m.heading_rate * t + p1) +
                                           0.5 * std::sin(2.3 * m.heading_rate * t + p2));
  Eigen::Vector3d v(speed * std::cos(heading), speed * std::sin(heading), 0.0);
  if (s.dimensions == 3 && m.max_speed > 0.0) {
    v.z() =
        m.bob_amplitude * (speed / m.max_speed) * std::sin(6.283185307179586 * m.bob_hz * t + p2);
  }
  return v;
}

synthetic::Mover draw_mover(const SceneScenario& s, sdk::SplitMix64& rng, double min_share,
                            double max_share, double min_speed, double max_speed) {
  synthetic::Mover m;
  m.share = rng.uniform(min_share, max_share);
  const double speed = rng.uniform(min_speed, max_speed);
  const double heading = rng.uniform(-3.141592653589793, 3.141592653589793);
  m.velocity = {speed * std::cos(heading), speed * std::sin(heading), 0.0};
  m.azimuth_deg = rng.uniform(-0.8 * s.max_azimuth_deg, 0.8 * s.max_azimuth_deg);
  m.width_deg = rng.uniform(4.0, 15.0);
  return m;
}

// The captured scans: is scan k inside its block's episode? The episode's mover is drawn from
// the block's stream, so it is one object over its consecutive scans.
std::optional<synthetic::Mover> capture_mover(const SceneScenario& s, uint64_t seed, uint32_t k) {
  const Capture& c = s.capture;
  sdk::SplitMix64 rng(sdk::derive_seed(seed ^ kCaptureStream, k / c.block));
  if (!(rng.uniform() < c.probability)) return std::nullopt;
  const uint32_t length = 1 + rng.below(c.max_length);
  const uint32_t start = rng.below(c.block - length + 1);
  const uint32_t offset = k % c.block;
  synthetic::Mover m = draw_mover(s, rng, c.min_share, c.max_share, c.min_speed, c.max_speed);
  m.width_deg = rng.uniform(20.0, 40.0);  // close by: it spans a wide sector
  if (offset < start || offset >= start + length) return std::nullopt;
  return m;
}

[[noreturn]] void unknown_scenario(const std::string& name, std::string_view spec) {
  std::string names;
  for (const std::string& n : synthetic_scenario_names()) names += (names.empty() ? "" : ", ") + n;
  throw InputError(std::string(spec) + ": unknown synthetic scenario '" + name +
                   "', expected one of " + names);
}

const Scenario& scenario(const std::string& name, std::string_view spec) {
  for (const Scenario& s : scenarios()) {
    if (s.name == name) return s;
  }
  unknown_scenario(name, spec);
}

const SceneScenario& scene_scenario(const std::string& name) {
  const SceneScenario* s = find_scene_scenario(name);
  if (s == nullptr) unknown_scenario(name, name);
  return *s;
}

template <class T>
T spec_number(std::string_view spec, std::string_view key, std::string_view text) {
  const std::optional<T> value = parse_number<T>(text);
  if (!value) {
    // A count or seed too large for its type is a number, just not one this key can hold.
    const std::string expected =
        std::is_integral_v<T>
            ? "a whole number from 0 to " + std::to_string(std::numeric_limits<T>::max())
            : std::string("a number");
    throw InputError(std::string(spec) + ": key '" + std::string(key) + "': expected " + expected +
                     ", found '" + std::string(text) + "'");
  }
  return *value;
}

class SyntheticScanSource final : public ScanSource {
 public:
  SyntheticScanSource(std::string_view spec) : name_(spec), sequence_(parse_synthetic_spec(spec)) {
    count_ = synthetic_scan_count(sequence_);
    truth_.reserve(count_);
    const bool scene = is_scene_scenario(sequence_.scenario);
    for (uint32_t k = 0; k < count_; ++k) {
      double stamp = 0.0;
      if (scene) {
        const synthetic::SceneSpec s = synthetic_scene_spec(sequence_, k, stamp);
        truth_.push_back({stamp, s.velocity});
        if (s.dimensions == 2) truth_.back().velocity.z() = 0.0;
        continue;
      }
      const synthetic::ScanSpec s = synthetic_scan_spec(sequence_, k, stamp);
      truth_.push_back({stamp, s.velocity});
      if (s.dimensions == 2) truth_.back().velocity.z() = 0.0;
    }
  }

  bool next(Scan& scan) override {
    if (cursor_ >= count_) return false;
    double stamp = 0.0;
    synthetic::LabeledScan labeled = synthetic_sequence_scan(sequence_, cursor_, stamp);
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
    for (const SceneScenario& s : kSceneScenarios) n.emplace_back(s.name);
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
  if (!is_scene_scenario(sequence.scenario))
    scenario(sequence.scenario, spec);  // validates the name
  if (colon == std::string_view::npos) return sequence;
  std::string_view keys = rest.substr(colon + 1);
  while (!keys.empty()) {
    const std::size_t comma = keys.find(',');
    const std::string_view item = keys.substr(0, comma);
    keys = comma == std::string_view::npos ? std::string_view() : keys.substr(comma + 1);
    const std::size_t equals = item.find('=');
    if (equals == std::string_view::npos) {
      throw InputError(std::string(spec) + ": expected key=value, found '" + std::string(item) +
                       "'");
    }
    const std::string_view key = item.substr(0, equals), value = item.substr(equals + 1);
    if (key == "seed") {
      sequence.seed = spec_number<uint64_t>(spec, key, value);
    } else if (key == "scans") {
      sequence.scans = spec_number<uint32_t>(spec, key, value);
      if (sequence.scans == 0)
        throw InputError(std::string(spec) + ": key 'scans': expected >= 1, found 0");
    } else if (key == "detections") {
      sequence.detections = spec_number<uint32_t>(spec, key, value);
      if (sequence.detections < 4) {
        throw InputError(std::string(spec) + ": key 'detections': expected >= 4, found " +
                         std::string(value));
      }
    } else if (key == "outliers") {
      sequence.outliers = spec_number<double>(spec, key, value);
      if (!(sequence.outliers >= 0.0 && sequence.outliers < 1.0)) {
        throw InputError(std::string(spec) +
                         ": key 'outliers': expected a fraction in [0, 1), found " +
                         std::string(value));
      }
    } else {
      throw InputError(std::string(spec) + ": unknown key '" + std::string(key) +
                       "', expected seed, scans, detections or outliers");
    }
  }
  return sequence;
}

bool is_scene_scenario(std::string_view name) { return find_scene_scenario(name) != nullptr; }

uint32_t synthetic_scan_count(const SyntheticSequence& sequence) {
  if (sequence.scans != 0) return sequence.scans;
  if (is_scene_scenario(sequence.scenario)) return scene_scenario(sequence.scenario).scans;
  return scenario(sequence.scenario, sequence.scenario).scans;
}

synthetic::SceneSpec synthetic_scene_spec(const SyntheticSequence& sequence, uint32_t k,
                                          double& stamp) {
  const SceneScenario& s = scene_scenario(sequence.scenario);
  stamp = static_cast<double>(k) / s.rate_hz;
  synthetic::SceneSpec spec;
  spec.seed = sdk::derive_seed(sequence.seed, k);
  sdk::SplitMix64 count_rng(sdk::derive_seed(sequence.seed ^ kCountStream, k));
  spec.detections =
      sequence.detections != 0
          ? sequence.detections
          : s.min_detections + count_rng.below(s.max_detections - s.min_detections + 1);
  spec.dimensions = s.dimensions;
  spec.velocity = scene_velocity(s, sequence.seed, stamp);
  spec.doppler_noise = s.doppler_noise;
  spec.azimuth_noise_deg = s.azimuth_noise_deg;
  spec.elevation_noise_deg = s.elevation_noise_deg;
  spec.min_range = s.min_range;
  spec.max_range = s.max_range;
  spec.max_azimuth_deg = s.max_azimuth_deg;
  spec.max_elevation_deg = s.max_elevation_deg;
  spec.with_snr = s.snr;
  spec.max_ghost_doppler = s.clutter.max_ghost_doppler;
  if (sequence.outliers >= 0.0) {  // the key replaces the clutter by ghosts only
    spec.ghost_fraction = sequence.outliers;
    return spec;
  }
  spec.ghost_fraction = s.clutter.ghost_fraction;
  if (const auto captured = capture_mover(s, sequence.seed, k)) {
    spec.movers.push_back(*captured);
    return spec;
  }
  const Clutter& c = s.clutter;
  sdk::SplitMix64 rng(sdk::derive_seed(sequence.seed ^ kMoverStream, k));
  const uint32_t movers = c.min_movers + rng.below(c.max_movers - c.min_movers + 1);
  for (uint32_t m = 0; m < movers; ++m) {
    spec.movers.push_back(
        draw_mover(s, rng, c.min_share, c.max_share, c.min_mover_speed, c.max_mover_speed));
  }
  return spec;
}

synthetic::LabeledScan synthetic_sequence_scan(const SyntheticSequence& sequence, uint32_t k,
                                               double& stamp) {
  if (is_scene_scenario(sequence.scenario)) {
    return synthetic::make_scene_scan(synthetic_scene_spec(sequence, k, stamp)).labeled;
  }
  return synthetic::make_scan(synthetic_scan_spec(sequence, k, stamp));
}

synthetic::ScanSpec synthetic_scan_spec(const SyntheticSequence& sequence, uint32_t k,
                                        double& stamp) {
  const Scenario& s = scenario(sequence.scenario, sequence.scenario);
  stamp = static_cast<double>(k) / s.rate_hz;
  synthetic::ScanSpec spec;
  spec.seed = sdk::derive_seed(sequence.seed, k);
  sdk::SplitMix64 rng(sdk::derive_seed(~sequence.seed, k));
  spec.detections =
      sequence.detections != 0
          ? sequence.detections
          : s.min_detections +
                static_cast<uint32_t>(rng.uniform() * (s.max_detections - s.min_detections + 1));
  spec.dimensions = s.dimensions;
  spec.velocity = s.velocity(stamp);
  spec.doppler_noise = s.noise;
  const bool dominated = s.dominant_outliers >= 0.0 && k % 100 >= 75;
  spec.outlier_fraction = sequence.outliers >= 0.0 ? sequence.outliers
                          : dominated              ? s.dominant_outliers
                                                   : s.outliers;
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

std::unique_ptr<ScanSource> open_synthetic(std::string_view spec,
                                           const SourceOptions& /*options*/) {
  return std::make_unique<SyntheticScanSource>(spec);
}

}  // namespace rave::io
