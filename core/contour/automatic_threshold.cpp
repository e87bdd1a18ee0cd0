#include "core/contour/automatic_threshold.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error/error.h"

namespace divitor::contour {

HistogramPeaks histogramPeaks(const Volume& volume, const char* where, double minSeparation) {
  if (volume.hu.empty()) throwBadInput(where, "empty volume: no threshold can be chosen");
  constexpr int lo = -32768, binWidth = 16, bins = 65536 / binWidth;
  std::vector<double> h(bins, 0.0);
  // Every voxel counts; a stride keeps it cheap on big volumes without losing peaks.
  const size_t stride = std::max<size_t>(1, volume.hu.size() / 4'000'000);
  for (size_t i = 0; i < volume.hu.size(); i += stride) h[static_cast<size_t>((volume.hu[i] - lo) / binWidth)] += 1;
  std::vector<double> smooth(bins, 0.0);
  for (int b = 0; b < bins; ++b)
    for (int d = -2; d <= 2; ++d)
      if (b + d >= 0 && b + d < bins) smooth[static_cast<size_t>(b)] += h[static_cast<size_t>(b + d)] * (3 - std::abs(d));
  const auto centre = [&](int b) { return lo + (b + 0.5) * binWidth; };
  const int top = static_cast<int>(std::max_element(smooth.begin(), smooth.end()) - smooth.begin());
  int best = -1;
  const int skip = static_cast<int>(std::ceil(minSeparation / binWidth));
  for (int b = 0; b < bins; ++b) {
    if (std::abs(b - top) < skip) continue;
    const double v = smooth[static_cast<size_t>(b)];
    const bool localMax = v > 0 && (b == 0 || v >= smooth[static_cast<size_t>(b - 1)]) &&
                          (b + 1 >= bins || v >= smooth[static_cast<size_t>(b + 1)]);
    if (localMax && (best < 0 || v > smooth[static_cast<size_t>(best)])) best = b;
  }
  if (best < 0)
    throwBadInput(where, "the HU histogram has one peak (at " + std::to_string(static_cast<int>(centre(top))) +
                             " HU): no threshold between air and material; configure one");
  // The lower of the two peaks is air.
  const int air = std::min(top, best), material = std::max(top, best);
  return {centre(air), centre(material)};
}

double automaticThreshold(const Volume& volume, const char* where) {
  const HistogramPeaks p = histogramPeaks(volume, where);
  return std::floor((p.air + p.material) / 2) + 0.5;
}

}  // namespace divitor::contour
