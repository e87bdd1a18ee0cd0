#pragma once
// Sub-boxes of a volume: the box that holds its material (the plaster and what is in it),
// and a copy of a box as a volume of its own placed where it was in patient space.
#include <array>

#include "core/image/volume.h"

namespace divitor {

// Inclusive voxel index ranges along i, j, k.
struct VoxelBox {
  std::array<int, 3> lo{0, 0, 0}, hi{-1, -1, -1};
  bool empty() const { return hi[0] < lo[0] || hi[1] < lo[1] || hi[2] < lo[2]; }
  std::array<int, 3> size() const { return {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1}; }
};

// The box of the voxels at or above `isoHu`, widened by `marginMm` on each side (clamped to
// the volume). A plane (column, row or slice) counts only when it has at least
// `minVoxelsPerPlane` such voxels, so that lone noise voxels in the air do not stretch the
// box to the field of view. Empty when nothing reaches the value.
VoxelBox materialBox(const Volume& volume, double isoHu, double marginMm, int minVoxelsPerPlane = 4);

// The voxels of `box` as a volume: same spacing and axes, origin at the box's first voxel.
// @pre box not empty and inside the volume.
Volume cropVolume(const Volume& volume, const VoxelBox& box);

}  // namespace divitor
