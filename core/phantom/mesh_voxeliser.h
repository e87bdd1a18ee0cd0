#pragma once
// Voxelising closed triangle meshes as a CT scanner sees them: each voxel holds the HU
// of air plus the fraction of it inside the union of the solids times (plaster − air).
// The fraction is the mean over N rays per voxel, parallel to the slice axis through a
// rank-1 lattice of the pixel's square, of the exact length of the ray inside the union
// within the voxel's slab. Inside-ness along a ray is the winding number of its
// crossings (entering where the face normal points against the ray), so overlapping
// solids (base, ridge, crowns) are one union without any boolean on the meshes. Point in
// triangle is decided by canonically ordered edge functions with a symbolic
// perturbation: a ray through a shared edge or vertex crosses the surface exactly once.
// A ray whose crossings do not balance (a mesh that is not closed) is moved by a tiny
// offset and cast again; the rays that stay unbalanced are counted as air and reported.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/vec.h"
#include "core/image/volume.h"
#include "core/mesh/mesh.h"
#include "core/phantom/voxeliser.h"

namespace divitor::phantom {

// An axial grid with square pixels and a slice spacing of its own (anisotropic voxels):
// columns along patient +x, rows along +y, slices along +z.
struct AxialGrid {
  std::array<int, 3> size{0, 0, 0};
  double pixelSpacing = 0.4, sliceSpacing = 0.4;  // mm
  Vec3 origin{};                                  // centre of voxel (0, 0, 0)
  Vec3 at(double i, double j, double k) const {
    return origin + Vec3{i * pixelSpacing, j * pixelSpacing, k * sliceSpacing};
  }
};

// Casts rays parallel to +z through a set of closed, outward oriented meshes (their
// triangles binned on an x-y grid of square cells).
class ZRayCaster {
 public:
  struct Crossing {
    double z = 0;
    int entering = 0;     // +1 entering the solid, −1 leaving it
    uint32_t solid = 0;   // index in the meshes given
  };
  // cellOrigin: lower corner of cell (0, 0); the bins cover cells × cells of `cell` mm.
  ZRayCaster(const std::vector<const Mesh*>& meshes, Vec2 cellOrigin, double cell, std::array<int, 2> cells);
  // Every crossing of the ray (x, y, −inf..inf), sorted by z. Appends nothing when (x, y)
  // is outside the bins.
  void cast(double x, double y, std::vector<Crossing>& out) const;
  // Winding number of solid `solid` at p (> 0: inside); a crossing at exactly p.z counts below.
  int winding(Vec3 p, uint32_t solid) const;

 private:
  struct Tri {
    Vec3 a, b, c;
    uint32_t solid;
  };
  std::vector<Tri> triangles_;
  std::vector<std::vector<uint32_t>> bins_;
  Vec2 origin_;
  double cell_;
  std::array<int, 2> cells_;
};

struct MeshVoxeliseOptions {
  HuValues hu;
  int rays = 16;            // per voxel (1..256)
  double blurSigma = 0;     // mm, Gaussian point spread (0: none)
  double noiseSigma = 25;   // HU
  uint64_t seed = 1;
  std::string noiseLabel;   // distinguishes the series of one exam
  int threads = 0;          // 0: hardware concurrency
  int16_t lowest = -1024, highest = 3071;
};

struct Occupancy {
  std::vector<float> fraction;  // per voxel, i fastest, then j, then k
  size_t unbalancedRays = 0;    // rays counted as air because the meshes are not closed there
};

// Pre: grid.size all > 0, meshes closed and outward oriented, in the grid's (patient) frame.
Occupancy meshOccupancy(const AxialGrid& grid, const std::vector<const Mesh*>& meshes, int rays, int threads);

// The occupancy as HU, blurred, with noise, clamped. unbalancedRays (optional) receives the count.
Volume voxeliseMeshes(const AxialGrid& grid, const std::vector<const Mesh*>& meshes, const MeshVoxeliseOptions& options,
                      size_t* unbalancedRays = nullptr);

// Separable Gaussian blur of a volume of floats; sigma in voxels per axis (0: that axis untouched);
// the borders repeat the edge voxel.
void gaussianBlur(std::vector<float>& values, std::array<int, 3> size, std::array<double, 3> sigma);

}  // namespace divitor::phantom
