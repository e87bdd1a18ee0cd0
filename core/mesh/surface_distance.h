#pragma once
// Distance between two surfaces, each a mesh or a point sample (e.g. the phantom's
// true-surface.ply), in both directions: how far the reconstruction is from the truth.
#include <cstdint>
#include <variant>
#include <vector>

#include "core/mesh/mesh.h"
#include "core/mesh/mesh_file.h"

namespace divitor {

struct DistanceStatistics {
  size_t samples = 0;
  double mean = 0, rms = 0, p95 = 0, p99 = 0, max = 0;  // mm
};

// Mean, rms, 95th and 99th percentiles (nearest rank) and maximum of a list of distances.
DistanceStatistics summarizeDistances(std::vector<double> distances);

struct SurfaceDistance {
  DistanceStatistics aToB;       // from A's samples to B
  DistanceStatistics bToA;       // from B's samples to A
  // Both directions' distances pooled (average symmetric surface distance, ASSD) for
  // mean, rms and p95; max is the Hausdorff distance of the samples.
  DistanceStatistics symmetric;
};

struct SurfaceDistanceOptions {
  size_t samplesPerMesh = 200000;  // area-uniform samples drawn on a mesh (a point cloud uses all its points)
  uint64_t seed = 1;
};

// From a surface's samples to the other surface: to a mesh, the exact point-to-triangle
// distance (AABB tree); to a point cloud, the distance to the nearest point, or with
// normals the distance to that point's tangent plane (which does not count the spacing
// between samples as error).
// @throws BadInput (where = "A" or "B") when a surface is empty.
SurfaceDistance surfaceDistance(const SurfaceData& a, const SurfaceData& b, const SurfaceDistanceOptions& options = {});

// One direction: distance from each query point to the surface.
std::vector<double> distancesToSurface(const std::vector<Vec3>& queries, const SurfaceData& surface);

}  // namespace divitor
