// Broken on purpose: RANSAC seeded from a global call counter instead of the call's seed, so the
// same input and seed give different samples on every call. plugin-check must fail
// `determinism`.
#include <atomic>
#include <cmath>
#include <span>

#include "rave/sdk/plugin.hpp"
#include "rave/sdk/random.hpp"

namespace {

std::atomic<uint64_t> g_calls{0};

class CounterSeededRansac final : public rave::sdk::OutlierRejector {
 public:
  explicit CounterSeededRansac(rave::sdk::ConfigReader&) {}
  void reject(const rave::sdk::RejectorCall& call, rave::sdk::RejectorResult& result) override {
    if (call.problem.size() < static_cast<std::size_t>(call.dimensions)) {
      throw rave::sdk::Error(RAVE_STATUS_TOO_FEW_DETECTIONS, "too few detections");
    }
    // Plain RANSAC without a refit, so that the answer is the best sample's exact fit and a
    // different sample shows in the bits.
    rave::sdk::SplitMix64 rng(g_calls.fetch_add(1));
    const uint32_t n = static_cast<uint32_t>(call.problem.size());
    const uint32_t s = static_cast<uint32_t>(call.dimensions);
    uint32_t sample[3];
    uint32_t best_support = 0;
    for (int k = 0; k < 50; ++k) {
      rave::sdk::sample_distinct(rng, n, s, sample);
      const auto v = rave::sdk::solve_minimal(call.problem, std::span<const uint32_t>(sample, s));
      if (!v) {
        ++result.degenerate_samples;
        continue;
      }
      uint32_t support = 0;
      for (uint32_t i = 0; i < n; ++i) support += std::abs(call.problem.residual(i, *v)) < 0.15;
      if (support > best_support) {
        best_support = support;
        result.velocity = *v;
      }
    }
    if (best_support == 0) throw rave::sdk::Error(RAVE_STATUS_DEGENERATE, "no usable sample");
    for (uint32_t i = 0; i < n; ++i) {
      result.inlier_mask[i] = std::abs(call.problem.residual(i, result.velocity)) < 0.15;
    }
    result.iterations = 50;
    result.termination = RAVE_TERMINATION_MAX_ITERATIONS;
    result.score = best_support;
  }
};

}  // namespace

RAVE_PLUGIN_LIBRARY(rave::sdk::describe_rejector<CounterSeededRansac>(
    "broken_ignores_seed", "0.0.1", "RANSAC seeded by a global call counter"))
