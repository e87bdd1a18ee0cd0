#pragma once
// A CT volume in Hounsfield units with its place in patient space (DICOM LPS, mm).
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/geometry/vec.h"

namespace divitor {

struct Volume {
  // Voxel counts along i (columns), j (rows), k (slices).
  std::array<int, 3> size{0, 0, 0};
  // Distance in mm between voxel centres along i, j, k (k from slice positions, not SliceThickness).
  Vec3 spacing{1, 1, 1};
  // Patient position of the centre of voxel (0,0,0).
  Vec3 origin{};
  // Unit directions of i, j, k in patient space. With gantry tilt, k is not
  // perpendicular to i and j: it follows the slice positions.
  std::array<Vec3, 3> axes{Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
  // HU values, i fastest, then j, then k.
  std::vector<int16_t> hu;

  size_t voxelCount() const {
    return static_cast<size_t>(size[0]) * static_cast<size_t>(size[1]) * static_cast<size_t>(size[2]);
  }
  size_t sliceVoxels() const { return static_cast<size_t>(size[0]) * static_cast<size_t>(size[1]); }
  size_t index(int i, int j, int k) const {
    return (static_cast<size_t>(k) * static_cast<size_t>(size[1]) + static_cast<size_t>(j)) *
               static_cast<size_t>(size[0]) + static_cast<size_t>(i);
  }
  int16_t at(int i, int j, int k) const { return hu[index(i, j, k)]; }
  int16_t* slice(int k) { return hu.data() + static_cast<size_t>(k) * sliceVoxels(); }
  const int16_t* slice(int k) const { return hu.data() + static_cast<size_t>(k) * sliceVoxels(); }
  // Patient position of a (possibly fractional) voxel index.
  Vec3 toPatient(double i, double j, double k) const {
    return origin + axes[0] * (i * spacing.x) + axes[1] * (j * spacing.y) + axes[2] * (k * spacing.z);
  }
};

}  // namespace divitor
