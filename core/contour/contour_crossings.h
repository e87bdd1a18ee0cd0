#pragma once
// Which contours of a layer cross themselves or each other. Marching squares never
// produces crossings, but resampling moves points by up to its tolerance, which can make
// the contours of two touching teeth cross; those contours are kept at full resolution.
#include <vector>

#include "core/contour/contour.h"

namespace divitor::contour {

// Indices of contours with a proper crossing (segments of one contour, non-adjacent, or
// of two contours) — by a uniform grid of segment boxes of size `cell`.
// @pre cell > 0.
std::vector<int> crossingContours(const Layer& layer, double cell);

}  // namespace divitor::contour
