#pragma once
// Voxelising placed casts into a CT volume with partial-volume effect: each voxel holds
// the mean HU over its cube (64 stratified samples where the surface passes through it),
// so the iso-surface at the half-way HU between air and plaster lies on the true
// surface to a small fraction of a voxel. Culling rests on the solids' conservative
// distance bounds: 8x8 tiles and voxels wholly on one side skip the sampling.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/image/volume.h"
#include "core/phantom/plaster_cast.h"
#include "core/phantom/rigid_transform.h"

namespace divitor::phantom {

struct PlacedCast {
  CastModel cast;
  RigidTransform toPatient;  // occlusal frame of the cast → patient (scanner) frame
};

// Axial grid: rows along patient +y, columns along +x, slices along +z.
struct VoxelGrid {
  std::array<int, 3> size{0, 0, 0};
  double spacing = 0.4;       // in-plane (rows and columns), mm
  double sliceSpacing = 0;    // between slices, mm; 0: the in-plane spacing (isotropic)
  Vec3 origin{};              // centre of voxel (0, 0, 0)
  double dz() const { return sliceSpacing > 0 ? sliceSpacing : spacing; }
  Vec3 step() const { return {spacing, spacing, dz()}; }
  Vec3 at(double i, double j, double k) const { return origin + Vec3{i * spacing, j * spacing, k * dz()}; }
};

struct HuValues {
  double air = -1000, plaster = 1800, metal = 3000;
  double threshold() const { return (air + plaster) / 2; }
};

struct VoxeliseOptions {
  HuValues hu;
  double noiseSigma = 25;  // HU
  uint64_t seed = 1;
  std::string noiseLabel;  // distinguishes the series of one exam
  int threads = 0;         // 0: hardware concurrency
  int16_t lowest = -1024, highest = 3071;  // clamp (what the stored pixels can hold)
};

// Pre: grid.size all > 0.
Volume voxelise(const VoxelGrid& grid, const std::vector<PlacedCast>& casts, const VoxeliseOptions& options);

}  // namespace divitor::phantom
