// Fuzzes the whole pipeline (gate, zero-velocity, ransac through the C ABI, ls, feasibility
// filter) with random scans: any values, NaN and infinities included, any count, 2-D or 3-D.
// Every scan must come back with a status; an emitted estimate must be finite with a mask of one
// flag per detection.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>

#include "rave/config.hpp"
#include "rave/loader.hpp"
#include "rave/pipeline/pipeline.hpp"

namespace {

struct Fixture {
  rave::Config config;
  rave::PluginRegistry registry;
  std::unique_ptr<rave::Pipeline> pipeline;

  Fixture() {
    config = rave::parse_config(
        "[pipeline]\nseed = 3\n[rejector]\nplugin = \"ransac\"\nmax_iterations = 200\n"
        "[solver]\nplugin = \"ls\"\n",
        "fuzz.toml");
    registry.load_path({RAVE_FUZZ_PLUGIN_DIR});
    pipeline = std::make_unique<rave::Pipeline>(config, registry);
  }
};

double value(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 15)) {
    case 0: {  // raw bits: NaN, infinities, subnormals, huge values
      const uint64_t bits = in.ConsumeIntegral<uint64_t>();
      double d;
      std::memcpy(&d, &bits, sizeof d);
      return d;
    }
    case 1:
      return 0.0;
    default:
      return in.ConsumeIntegral<int16_t>() / 256.0;  // [-128, 128) in 1/256 steps
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Fixture fixture;
  FuzzedDataProvider in(data, size);
  fixture.pipeline->reset();
  const int scans = in.ConsumeIntegralInRange<int>(1, 4);
  double stamp = 0.0;
  for (int k = 0; k < scans && in.remaining_bytes() > 0; ++k) {
    rave::Scan scan;
    stamp += in.ConsumeIntegralInRange<int>(0, 1000) / 100.0;
    scan.stamp = stamp;
    const bool planar = in.ConsumeBool();
    const bool with_snr = in.ConsumeBool();
    const int count = in.ConsumeIntegralInRange<int>(0, 80);
    for (int i = 0; i < count; ++i) {
      scan.x.push_back(value(in));
      scan.y.push_back(value(in));
      scan.z.push_back(planar ? 0.0 : value(in));
      scan.doppler.push_back(value(in));
      if (with_snr) scan.snr.push_back(value(in));
    }
    const rave::ScanEstimate e = fixture.pipeline->process(scan, static_cast<uint64_t>(k));
    if (e.inlier_mask.size() != scan.size()) __builtin_trap();
    if (e.emitted()) {
      for (int c = 0; c < e.dimensions; ++c) {
        if (!std::isfinite(e.velocity(c))) __builtin_trap();
      }
      if (e.inliers > scan.size()) __builtin_trap();
    } else if (e.status == rave::EstimateStatus::failed && e.failure.empty()) {
      __builtin_trap();  // a failed scan says why
    }
  }
  return 0;
}
