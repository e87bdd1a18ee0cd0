#pragma once
// The point of a triangle closest to a query point (Ericson, "Real-Time Collision
// Detection", §5.1.5: Voronoi regions of the vertices, edges and face).
#include "core/geometry/vec.h"

namespace divitor {

// Works for degenerate triangles too (a segment or a single point: a = b = c).
Vec3 closestPointOnTriangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c);

}  // namespace divitor
