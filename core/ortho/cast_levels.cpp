#include "core/ortho/cast_levels.h"

#include <algorithm>
#include <string>

#include "core/error/error.h"

namespace divitor::ortho {

namespace {

std::vector<size_t> plasterPerSlice(const Volume& volume, int plasterHu) {
  std::vector<size_t> counts(static_cast<size_t>(volume.size[2]), 0);
  const size_t n = volume.sliceVoxels();
  for (int k = 0; k < volume.size[2]; ++k) {
    const int16_t* s = volume.slice(k);
    size_t c = 0;
    for (size_t p = 0; p < n; ++p) c += s[p] >= plasterHu ? 1 : 0;
    counts[static_cast<size_t>(k)] = c;
  }
  return counts;
}

}  // namespace

CastLevels findCastLevels(const Volume& volume, int plasterHu, const char* where, const CastLevelOptions& options) {
  CastLevels levels;
  levels.plasterPixels = plasterPerSlice(volume, plasterHu);
  const auto& a = levels.plasterPixels;
  const int slices = volume.size[2];
  const auto fullest = std::max_element(a.begin(), a.end());
  if (*fullest == 0) throwBadInput(where, "no plaster at or above " + std::to_string(plasterHu) + " HU");
  const int peak = static_cast<int>(fullest - a.begin());
  const double slabMin = options.slabFraction * static_cast<double>(*fullest);
  auto isSlab = [&](int k) { return static_cast<double>(a[static_cast<size_t>(k)]) >= slabMin; };
  int lo = peak, hi = peak;
  while (lo > 0 && isSlab(lo - 1)) --lo;
  while (hi + 1 < slices && isSlab(hi + 1)) ++hi;
  size_t below = 0, above = 0;
  for (int k = 0; k < lo; ++k) below += a[static_cast<size_t>(k)];
  for (int k = hi + 1; k < slices; ++k) above += a[static_cast<size_t>(k)];
  if (below == 0 && above == 0)
    throwBadInput(where, "no crowns: the plaster ends with the base (slices " + std::to_string(lo) + ".." +
                             std::to_string(hi) + ")");
  levels.crownStep = above > below ? 1 : -1;
  levels.baseEdge = levels.crownStep > 0 ? hi : lo;
  levels.baseBack = levels.crownStep > 0 ? lo : hi;
  int end = levels.baseEdge;
  for (int k = levels.baseEdge + levels.crownStep; k >= 0 && k < slices; k += levels.crownStep)
    if (a[static_cast<size_t>(k)] > 0) end = k;
  levels.crownEnd = end;

  return levels;
}

}  // namespace divitor::ortho
