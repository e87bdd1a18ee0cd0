#pragma once
// A small deterministic random stream (SplitMix64, Steele et al. 2014): the same seed
// gives the same phantom on every machine and with any number of threads, since
// every consumer (tooth jitter, bubbles, each slice's noise) derives its own stream.
#include <cmath>
#include <cstdint>
#include <string_view>

namespace divitor::phantom {

class RandomStream {
 public:
  explicit RandomStream(uint64_t seed) : state_(seed) {}
  // A stream for one purpose: the seed mixed with a label and an index.
  RandomStream(uint64_t seed, std::string_view label, uint64_t index = 0) : state_(seed) {
    for (char c : label) state_ = mix(state_ ^ static_cast<uint8_t>(c));
    state_ = mix(state_ ^ index);
  }

  uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ULL;
    return mix(state_);
  }
  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal (Box–Muller; the second value is dropped for simplicity).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

  static uint64_t mix(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

 private:
  uint64_t state_;
};

}  // namespace divitor::phantom
