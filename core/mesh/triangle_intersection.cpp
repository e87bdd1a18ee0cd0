#include "core/mesh/triangle_intersection.h"

#include <algorithm>
#include <cmath>

#include "core/mesh/predicates.h"

namespace divitor {

namespace {

int sign(double v) { return (v > 0) - (v < 0); }

Vec2 project(Vec3 p, int drop);

// Drops the coordinate along which the plane of a, b, c is steepest; the projection keeps
// orientation signs exact (up to one global sign) for points in that plane. Chosen by
// the exact orient2d of each projection: a rounded normal can vanish for a sliver.
int dominantAxis(Vec3 a, Vec3 b, Vec3 c) {
  int best = 2;
  double bestArea = -1;
  for (int drop = 0; drop < 3; ++drop) {
    const double area = std::abs(orient2d(project(a, drop), project(b, drop), project(c, drop)));
    if (area > bestArea) {
      bestArea = area;
      best = drop;
    }
  }
  return best;
}

Vec2 project(Vec3 p, int drop) {
  if (drop == 0) return {p.y, p.z};
  if (drop == 1) return {p.z, p.x};
  return {p.x, p.y};
}

bool onSegment2(Vec2 p, Vec2 q, Vec2 r) {  // q on segment pr, given collinear
  return q.x <= std::max(p.x, r.x) && q.x >= std::min(p.x, r.x) && q.y <= std::max(p.y, r.y) &&
         q.y >= std::min(p.y, r.y);
}

bool segmentsIntersect2(Vec2 p1, Vec2 q1, Vec2 p2, Vec2 q2) {
  const int o1 = sign(orient2d(p1, q1, p2)), o2 = sign(orient2d(p1, q1, q2));
  const int o3 = sign(orient2d(p2, q2, p1)), o4 = sign(orient2d(p2, q2, q1));
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && onSegment2(p1, p2, q1)) return true;
  if (o2 == 0 && onSegment2(p1, q2, q1)) return true;
  if (o3 == 0 && onSegment2(p2, p1, q2)) return true;
  if (o4 == 0 && onSegment2(p2, q1, q2)) return true;
  return false;
}

bool pointInTriangle2(Vec2 p, Vec2 a, Vec2 b, Vec2 c) {
  const int d1 = sign(orient2d(a, b, p)), d2 = sign(orient2d(b, c, p)), d3 = sign(orient2d(c, a, p));
  const bool hasNeg = d1 < 0 || d2 < 0 || d3 < 0, hasPos = d1 > 0 || d2 > 0 || d3 > 0;
  return !(hasNeg && hasPos);
}

bool coplanarTrianglesIntersect(Vec3 a0, Vec3 a1, Vec3 a2, Vec3 b0, Vec3 b1, Vec3 b2) {
  const int drop = dominantAxis(a0, a1, a2);
  const Vec2 a[3] = {project(a0, drop), project(a1, drop), project(a2, drop)};
  const Vec2 b[3] = {project(b0, drop), project(b1, drop), project(b2, drop)};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (segmentsIntersect2(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3])) return true;
  return pointInTriangle2(a[0], b[0], b[1], b[2]) || pointInTriangle2(b[0], a[0], a[1], a[2]);
}

bool coplanarSegmentIntersectsTriangle(Vec3 p, Vec3 q, Vec3 a, Vec3 b, Vec3 c) {
  const int drop = dominantAxis(a, b, c);
  const Vec2 p2 = project(p, drop), q2 = project(q, drop);
  const Vec2 t[3] = {project(a, drop), project(b, drop), project(c, drop)};
  if (pointInTriangle2(p2, t[0], t[1], t[2]) || pointInTriangle2(q2, t[0], t[1], t[2])) return true;
  for (int i = 0; i < 3; ++i)
    if (segmentsIntersect2(p2, q2, t[i], t[(i + 1) % 3])) return true;
  return false;
}

}  // namespace

bool segmentIntersectsTriangle(Vec3 p, Vec3 q, Vec3 a, Vec3 b, Vec3 c) {
  const int sp = sign(orient3d(a, b, c, p)), sq = sign(orient3d(a, b, c, q));
  if (sp == sq && sp != 0) return false;
  if (sp == 0 && sq == 0) return coplanarSegmentIntersectsTriangle(p, q, a, b, c);
  // The segment crosses (or touches) the plane: it meets the triangle when the line pq
  // passes on the same side of all three edges.
  const int s1 = sign(orient3d(p, q, a, b)), s2 = sign(orient3d(p, q, b, c)), s3 = sign(orient3d(p, q, c, a));
  const bool hasNeg = s1 < 0 || s2 < 0 || s3 < 0, hasPos = s1 > 0 || s2 > 0 || s3 > 0;
  return !(hasNeg && hasPos);
}

bool trianglesIntersect(Vec3 a0, Vec3 a1, Vec3 a2, Vec3 b0, Vec3 b1, Vec3 b2) {
  const int sb0 = sign(orient3d(a0, a1, a2, b0)), sb1 = sign(orient3d(a0, a1, a2, b1)), sb2 = sign(orient3d(a0, a1, a2, b2));
  if (sb0 == sb1 && sb1 == sb2 && sb0 != 0) return false;
  if (sb0 == 0 && sb1 == 0 && sb2 == 0) return coplanarTrianglesIntersect(a0, a1, a2, b0, b1, b2);
  const int sa0 = sign(orient3d(b0, b1, b2, a0)), sa1 = sign(orient3d(b0, b1, b2, a1)), sa2 = sign(orient3d(b0, b1, b2, a2));
  if (sa0 == sa1 && sa1 == sa2 && sa0 != 0) return false;
  // Not coplanar: the intersection, if any, is a segment whose ends lie on edges.
  return segmentIntersectsTriangle(a0, a1, b0, b1, b2) || segmentIntersectsTriangle(a1, a2, b0, b1, b2) ||
         segmentIntersectsTriangle(a2, a0, b0, b1, b2) || segmentIntersectsTriangle(b0, b1, a0, a1, a2) ||
         segmentIntersectsTriangle(b1, b2, a0, a1, a2) || segmentIntersectsTriangle(b2, b0, a0, a1, a2);
}

bool trianglesSharingVertexOverlap(Vec3 v, Vec3 a1, Vec3 a2, Vec3 b1, Vec3 b2) {
  return segmentIntersectsTriangle(a1, a2, v, b1, b2) || segmentIntersectsTriangle(b1, b2, v, a1, a2);
}

bool trianglesSharingEdgeOverlap(Vec3 u, Vec3 v, Vec3 a, Vec3 b) {
  if (orient3d(u, v, a, b) != 0) return false;
  const int drop = dominantAxis(u, v, a);
  const Vec2 u2 = project(u, drop), v2 = project(v, drop);
  return sign(orient2d(u2, v2, project(a, drop))) == sign(orient2d(u2, v2, project(b, drop)));
}

}  // namespace divitor
