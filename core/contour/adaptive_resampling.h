#pragma once
// Resampling of a closed contour with spacing that follows curvature: a chord of length L
// across an arc of radius R deviates from it by L²/(8R), so L = sqrt(8·tolerance·R) keeps
// the deviation below the tolerance; straight runs get the maximal spacing.
#include <vector>

#include "core/geometry/vec.h"

namespace divitor::contour {

struct ResamplingOptions {
  double tolerance = 0.1;    // allowed chord deviation, same unit as the points
  double minSpacing = 0.5;   // never closer than this
  double maxSpacing = 4.0;   // never farther than this
  double curvatureWindow = 1.5;  // arc length on each side over which the turning angle is measured
  int minPoints = 6;
};

// Local curvature estimate at each point: turning angle between the chords to the points
// `window` arc length before and after, divided by the arc length between them.
// @pre loop closed (no repeated closing point), at least 3 points.
std::vector<double> curvatureOf(const std::vector<Vec2>& loop, double window);

// New points on the polyline (the original geometry, not smoothed), keeping its orientation.
// @pre loop closed, at least 3 points, options positive with minSpacing <= maxSpacing.
std::vector<Vec2> resampleAdaptive(const std::vector<Vec2>& loop, const ResamplingOptions& options);

}  // namespace divitor::contour
