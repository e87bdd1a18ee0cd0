#include "core/phantom/scanner_noise.h"

#include <cmath>
#include <numbers>

#include "core/phantom/random_stream.h"

namespace divitor::phantom {

void addScannerNoise(std::span<float> slice, double sigma, uint64_t seed, const std::string& label, int sliceIndex) {
  if (sigma <= 0) return;
  RandomStream random(seed, "noise:" + label, static_cast<uint64_t>(sliceIndex));
  // Box–Muller, both values of each pair used.
  for (size_t i = 0; i < slice.size(); i += 2) {
    const double u1 = 1.0 - random.uniform(), u2 = random.uniform();
    const double r = sigma * std::sqrt(-2.0 * std::log(u1));
    const double t = 2 * std::numbers::pi * u2;
    slice[i] += static_cast<float>(r * std::cos(t));
    if (i + 1 < slice.size()) slice[i + 1] += static_cast<float>(r * std::sin(t));
  }
}

}  // namespace divitor::phantom
