#include "core/image/volume_crop.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace divitor {

namespace {

// First and last index whose count reaches `minCount`; {0, -1} when none does.
std::array<int, 2> occupiedRange(const std::vector<int>& counts, int minCount) {
  int first = -1, last = -1;
  for (int n = 0; n < static_cast<int>(counts.size()); ++n)
    if (counts[n] >= minCount) {
      if (first < 0) first = n;
      last = n;
    }
  if (first < 0) return {0, -1};
  return {first, last};
}

}  // namespace

VoxelBox materialBox(const Volume& volume, double isoHu, double marginMm, int minVoxelsPerPlane) {
  std::vector<int> perI(volume.size[0], 0), perJ(volume.size[1], 0), perK(volume.size[2], 0);
  const int16_t* v = volume.hu.data();
  for (int k = 0; k < volume.size[2]; ++k)
    for (int j = 0; j < volume.size[1]; ++j)
      for (int i = 0; i < volume.size[0]; ++i, ++v)
        if (*v >= isoHu) {
          ++perI[i];
          ++perJ[j];
          ++perK[k];
        }
  VoxelBox box;
  const std::array<const std::vector<int>*, 3> counts{&perI, &perJ, &perK};
  const std::array<double, 3> spacing{volume.spacing.x, volume.spacing.y, volume.spacing.z};
  for (int a = 0; a < 3; ++a) {
    const auto range = occupiedRange(*counts[a], minVoxelsPerPlane);
    if (range[1] < range[0]) return VoxelBox{};
    const int margin = static_cast<int>(std::ceil(marginMm / std::max(spacing[a], 1e-6)));
    box.lo[a] = std::max(0, range[0] - margin);
    box.hi[a] = std::min(volume.size[a] - 1, range[1] + margin);
  }
  return box;
}

Volume cropVolume(const Volume& volume, const VoxelBox& box) {
  Volume out;
  out.size = box.size();
  out.spacing = volume.spacing;
  out.axes = volume.axes;
  out.origin = volume.toPatient(box.lo[0], box.lo[1], box.lo[2]);
  out.hu.resize(out.voxelCount());
  int16_t* to = out.hu.data();
  const size_t row = static_cast<size_t>(out.size[0]) * sizeof(int16_t);
  for (int k = box.lo[2]; k <= box.hi[2]; ++k)
    for (int j = box.lo[1]; j <= box.hi[1]; ++j, to += out.size[0])
      std::memcpy(to, volume.hu.data() + volume.index(box.lo[0], j, k), row);
  return out;
}

}  // namespace divitor
