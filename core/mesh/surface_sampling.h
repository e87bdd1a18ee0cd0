#pragma once
// Uniform random points on a mesh's surface (area-weighted face choice, then uniform
// barycentric coordinates: Turk, "Generating random points in triangles", Graphics Gems 1990).
#include <cstdint>
#include <vector>

#include "core/mesh/mesh.h"

namespace divitor {

// `count` points, deterministic for a given seed; empty when the mesh has no area.
// Each point comes with the unit normal of the face it lies on.
PointCloud sampleSurface(const Mesh& mesh, size_t count, uint64_t seed = 1);

}  // namespace divitor
