#pragma once
// Adaptive triangulation between two corresponding contours (the method's tiling):
// each point of P gets its nearest point of Q, found by walking along Q from the last
// neighbour found (so the correspondence is monotone); where strong curvature maps
// several points of P to one point of Q before a jump, the run is spread over the
// skipped points for continuity; then three cases add the triangles between
// consecutive points of P: same neighbour (one triangle), next neighbour (two triangles
// on the shorter diagonal), a jump (a fan on each side split where the skipped points
// are nearer to the next point of P).
#include <vector>

#include "core/surface/band.h"

namespace divitor::surface {

// @pre p and q closed (no repeated closing point), at least 3 points each, running the
//      same way round; no two consecutive points equal.
// @post m+n triangles (BandTriangle indices: P then Q), each edge of P and of Q used by
//      exactly one triangle, in the orientation of band.h.
BandPath adaptivePath(const std::vector<Vec2>& p, const std::vector<Vec2>& q);
std::vector<BandTriangle> tileAdaptive(const std::vector<Vec2>& p, const std::vector<Vec2>& q);

}  // namespace divitor::surface
