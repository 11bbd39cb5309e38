// Reading speed of the data set readers: a RadarScenes sequence of 60,000 detections (4 radars,
// 800 scenes of 75 detections, 20 s of 42 Hz odometry) written once in RadarScenes' own layout
// (float32 members, as distributed), then read whole (`io/radarscenes/rig`) or as one radar's
// scan source (`io/radarscenes/radar1`, which reads the whole file too), and the same sequence
// as canonical CSV (`io/canonical_csv/radar1`) for comparison. Counter: detections read.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>

#include "../tests/io/dataset_files.hpp"
#include "rave/io/radarscenes.hpp"

namespace rave::bench {

namespace {

namespace fs = std::filesystem;

constexpr int kScenes = 800, kDetections = 75;

const fs::path& sequence_dir() {
  static const fs::path dir = [] {
    const fs::path root = test::fresh_folder("io_bench");
    test::RadarScenesFiles f;
    f.first_timestamp = 1'000'000'000'000;
    f.sensors = {{1, 3.663, -0.873, -1.484},
                 {2, 3.86, -0.70, -0.436},
                 {3, 3.86, 0.70, 0.436},
                 {4, 3.663, 0.873, 1.484}};
    for (int k = 0; k < 850; ++k) {
      f.odometry.push_back(
          {f.first_timestamp + 23'800 * k, 0.3 * k, 0.01 * k, 0.001 * k, 12.0, 0.05});
    }
    for (int s = 0; s < kScenes; ++s) {
      std::vector<test::RsDetection> detections(kDetections);
      for (int i = 0; i < kDetections; ++i) {
        detections[static_cast<std::size_t>(i)] = {0,
                                                   0,
                                                   5.0 + 0.7 * i,
                                                   -1.0 + 0.027 * i,
                                                   3.0,
                                                   -10.0 * std::cos(0.1 * i),
                                                   i % 5 == 0 ? 0 : 11};
      }
      test::add_scene(f, f.first_timestamp + 25'000 * s, 1 + s % 4, detections);
    }
    test::write_radarscenes(f, root / "sequence_1");
    io::write_sequence(
        io::find_radar(io::read_radarscenes_sequence(root / "sequence_1"), "radar1").scans, {},
        root / "radar1_csv");
    return root / "sequence_1";
  }();
  return dir;
}

void read_rig(benchmark::State& state) {
  std::size_t detections = 0;
  for (auto _ : state) {
    const io::RigRecording rig = io::read_radarscenes_sequence(sequence_dir());
    detections = 0;
    for (const auto& radar : rig.radars) {
      for (const auto& scan : radar.scans) detections += scan.size();
    }
    benchmark::DoNotOptimize(detections);
  }
  state.counters["detections"] = static_cast<double>(detections);
}

void read_source(benchmark::State& state, std::string spec) {
  std::size_t detections = 0;
  for (auto _ : state) {
    const auto source = io::open_source(spec);
    detections = 0;
    for (const Scan& scan : io::read_all(*source)) detections += scan.size();
    benchmark::DoNotOptimize(detections);
  }
  state.counters["detections"] = static_cast<double>(detections);
}

}  // namespace

void register_io_benchmarks() {
  const fs::path dir = sequence_dir();
  register_guarded("io/radarscenes/rig/detections=60000", read_rig)->Unit(benchmark::kMillisecond);
  register_guarded("io/radarscenes/radar1", read_source, "radarscenes:" + dir.string() + ":radar1")
      ->Unit(benchmark::kMillisecond);
  register_guarded("io/canonical_csv/radar1", read_source,
                   (dir.parent_path() / "radar1_csv").string())
      ->Unit(benchmark::kMillisecond);
}

}  // namespace rave::bench
