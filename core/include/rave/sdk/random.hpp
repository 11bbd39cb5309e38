// rave/sdk/random.hpp - the project's only source of randomness.
//
// Why our own generator: std::mt19937 is portable but std::uniform_int_distribution and
// std::normal_distribution are not, so the same seed would give different samples with libstdc++
// and libc++. SplitMix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number generators",
// OOPSLA 2014) is tiny, passes BigCrush and is specified to the bit, as are the distributions
// below. Same seed, same bits, on any compiler and standard library.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace rave::sdk {

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}

  uint64_t next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Uniform in [0, n), n > 0. Lemire's multiply-shift with rejection: unbiased and portable.
  uint32_t below(uint32_t n) {
    uint64_t product = (next() >> 32) * n;
    auto low = static_cast<uint32_t>(product);
    if (low < n) {
      const uint32_t threshold = static_cast<uint32_t>(-n) % n;
      while (low < threshold) {
        product = (next() >> 32) * n;
        low = static_cast<uint32_t>(product);
      }
    }
    return static_cast<uint32_t>(product >> 32);
  }

  // Standard normal by the Box-Muller transform (one of the pair is discarded for simplicity).
  double normal() {
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  uint64_t state_;
};

// Mixes a base seed with a stream index (scan number, thread, trial) into an independent seed,
// so that scan k gets the same random stream whichever thread or order processes it.
inline uint64_t derive_seed(uint64_t base, uint64_t stream) {
  SplitMix64 mix(base ^ (stream * 0xd1b54a32d192ed03ULL));
  return mix.next();
}

// Draws k distinct indices from [0, n) into out[0..k) (k <= n, k small): rejection of repeats,
// cheap for the 2- or 3-point samples of RANSAC.
inline void sample_distinct(SplitMix64& rng, uint32_t n, uint32_t k, uint32_t* out) {
  for (uint32_t i = 0; i < k; ++i) {
    bool repeated = true;
    while (repeated) {
      out[i] = rng.below(n);
      repeated = false;
      for (uint32_t j = 0; j < i; ++j) repeated = repeated || out[j] == out[i];
    }
  }
}

}  // namespace rave::sdk
