#pragma once
// Consistent orientation of a mesh's faces, and outward orientation of closed parts.
#include <cstddef>

#include "core/mesh/mesh.h"

namespace divitor {

struct OrientationResult {
  size_t flippedFaces = 0;       // faces whose orientation differs from the input's
  size_t flippedComponents = 0;  // closed components turned outward as a whole
  bool orientable = true;        // false: some component (e.g. a Möbius band) has no consistent orientation
};

// Propagates the orientation of each edge-connected patch from its first face across
// edges shared by exactly two faces (breadth-first), flipping neighbours that traverse
// the shared edge in the same direction; then flips every patch that is closed (no
// boundary or non-manifold edge) and has negative signed volume, so its normals point out.
OrientationResult orientOutward(Mesh& mesh);

// Signed volume enclosed by the faces (divergence theorem); positive for a closed,
// outward-oriented surface.
double signedVolume(const Mesh& mesh);
double surfaceArea(const Mesh& mesh);

}  // namespace divitor
