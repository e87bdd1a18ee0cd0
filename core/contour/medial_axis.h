#pragma once
// Approximate medial axis of a polygon: the Voronoi diagram of densely sampled boundary
// points (which converges to the segment Voronoi diagram as the sampling gets denser),
// keeping the Voronoi vertices inside the polygon; each carries the radius of its
// inscribed circle, the distance to the boundary. Necks of a shape are the local
// minima of that radius along the axis.
#include <vector>

#include "core/geometry/vec.h"

namespace divitor::contour {

struct MedialPoint {
  Vec2 centre;
  double radius = 0;  // distance from centre to the nearest boundary point
};

struct MedialAxis {
  std::vector<MedialPoint> points;
  std::vector<std::pair<int, int>> edges;  // Voronoi edges with both ends inside
};

// @pre loops closed (outer boundary first, optional holes), each at least 3 points, not
//      crossing; sampleSpacing > 0 (about a tenth of the narrowest neck gives good radii).
MedialAxis medialAxis(const std::vector<std::vector<Vec2>>& loops, double sampleSpacing);

// Distance from p to the nearest point of any loop edge, and that nearest point.
double distanceToLoops(const std::vector<std::vector<Vec2>>& loops, Vec2 p, Vec2* nearest = nullptr);

}  // namespace divitor::contour
