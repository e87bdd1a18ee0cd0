#pragma once
// Exact triangle–triangle intersection tests on orient3d/orient2d (predicates.h), for
// self-intersection checks. Touching counts as intersecting.
#include "core/geometry/vec.h"

namespace divitor {

// Closed segment pq against closed triangle abc (non-degenerate).
bool segmentIntersectsTriangle(Vec3 p, Vec3 q, Vec3 a, Vec3 b, Vec3 c);

// Two closed, non-degenerate triangles share at least one point.
bool trianglesIntersect(Vec3 a0, Vec3 a1, Vec3 a2, Vec3 b0, Vec3 b1, Vec3 b2);

// Triangles of a mesh that share vertex v: (v, a1, a2) and (v, b1, b2). True when they
// meet anywhere but at v: the opposite edge of one meets the other (the intersection is
// convex, contains v, and ends on an opposite edge).
bool trianglesSharingVertexOverlap(Vec3 v, Vec3 a1, Vec3 a2, Vec3 b1, Vec3 b2);

// Triangles sharing edge uv: (u, v, a) and (v, u, b) or with any orientation. True when
// they meet beyond the edge, which happens only when they are coplanar and fold onto
// each other (a and b on the same side of uv).
bool trianglesSharingEdgeOverlap(Vec3 u, Vec3 v, Vec3 a, Vec3 b);

}  // namespace divitor
