#include "core/ingest/air_gap.h"

#include <vector>

namespace divitor::ingest {

namespace {

std::vector<bool> emptySlices(const Volume& v, const AirGapOptions& options) {
  std::vector<bool> empty(static_cast<size_t>(v.size[2]));
  const size_t n = v.sliceVoxels();
  const auto threshold = static_cast<int16_t>(options.materialHu);
  for (int k = 0; k < v.size[2]; ++k) {
    const int16_t* s = v.slice(k);
    size_t material = 0;
    for (size_t i = 0; i < n; ++i) material += s[i] >= threshold ? 1 : 0;
    empty[static_cast<size_t>(k)] = static_cast<double>(material) <= options.emptyFraction * static_cast<double>(n);
  }
  return empty;
}

int countNonEmpty(const std::vector<bool>& empty, int from, int to) {  // [from, to)
  int count = 0;
  for (int k = from; k < to; ++k) count += empty[static_cast<size_t>(k)] ? 0 : 1;
  return count;
}

}  // namespace

std::optional<AirGap> findAirGap(const Volume& volume, const AirGapOptions& options) {
  const int slices = volume.size[2];
  if (slices < 3 || volume.hu.size() != volume.voxelCount()) return std::nullopt;
  const std::vector<bool> empty = emptySlices(volume, options);
  std::optional<AirGap> best;
  for (int k = 0; k < slices;) {
    if (!empty[static_cast<size_t>(k)]) {
      ++k;
      continue;
    }
    int end = k;
    while (end + 1 < slices && empty[static_cast<size_t>(end + 1)]) ++end;
    const bool inner = countNonEmpty(empty, 0, k) >= options.minBlockSlices &&
                       countNonEmpty(empty, end + 1, slices) >= options.minBlockSlices;
    if (inner && end - k + 1 >= options.minGapSlices && (!best || end - k > best->lastEmpty - best->firstEmpty)) {
      best = AirGap{k, end, (k + end + 1) / 2, true};
    }
    k = end + 1;
  }
  if (!best) return std::nullopt;
  // Patient S of the two sides' middles decides which is the upper (maxillary) cast.
  const double cx = (volume.size[0] - 1) / 2.0, cy = (volume.size[1] - 1) / 2.0;
  const double lowZ = volume.toPatient(cx, cy, best->firstEmpty / 2.0).z;
  const double highZ = volume.toPatient(cx, cy, (best->lastEmpty + slices) / 2.0).z;
  best->lowSideIsMandible = lowZ < highZ;
  return best;
}

}  // namespace divitor::ingest
