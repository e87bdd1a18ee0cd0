#pragma once
// Scanner-like noise: white Gaussian noise of a given standard deviation (HU) added to
// one slice, from a stream of its own (seed, series label, slice index), so the result
// does not depend on which thread computed the slice.
#include <cstdint>
#include <span>
#include <string>

namespace divitor::phantom {

void addScannerNoise(std::span<float> slice, double sigma, uint64_t seed, const std::string& label, int sliceIndex);

}  // namespace divitor::phantom
