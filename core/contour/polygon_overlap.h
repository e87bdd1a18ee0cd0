#pragma once
// Area shared by two planar regions, each bounded by closed loops (even-odd: an outer
// boundary with its holes). Scanline integration: on each of many horizontal lines the
// exact inside intervals of both regions are intersected, so the result is exact along x
// and converges with the line spacing along y. Used for the correspondence of contours of
// consecutive slices, where bounding boxes would overlap almost everywhere on a horseshoe.
#include <vector>

#include "core/geometry/vec.h"

namespace divitor::contour {

using Region = std::vector<const std::vector<Vec2>*>;

// @pre loops closed, at least 3 points each; lineSpacing > 0.
double overlapArea(const Region& a, const Region& b, double lineSpacing);

// Convenience for two simple polygons.
double overlapArea(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double lineSpacing);

}  // namespace divitor::contour
