#pragma once
// Which tiling a band gets. The adaptive walk (adaptive_triangulation.h) looks only a few
// points ahead on Q, so where Q has a pocket longer than that look-ahead (a slit between
// two crowns about to separate, opening into a cavity, above a contour without one) it
// lags at the pocket's mouth, then catches up across the pocket: the band twists across a
// whole crown and folds through itself. A band that folds is tiled again by the
// minimal-area tiling (optimal_tiling.h), which is global and does not lag.
#include <vector>

#include "core/surface/band.h"

namespace divitor::surface {

// Two triangles of the band meet other than along the edges and corners they share, with
// P on one plane and Q on a parallel one (any heights: an affine map keeps intersections).
bool bandFolds(const std::vector<Vec2>& p, const std::vector<Vec2>& q, const std::vector<BandTriangle>& triangles);

enum class BandFold { None, Retiled, Kept };  // Kept: the minimal-area band folds too

// @pre as tileAdaptive. @post as tileAdaptive; the adaptive band unless it folds and the
//      minimal-area band does not. fold (optional) receives which happened.
std::vector<BandTriangle> tileBand(const std::vector<Vec2>& p, const std::vector<Vec2>& q, BandFold* fold = nullptr);

// The minimal-area band (from the first start on P whose band does not fold, else the
// first): for an adaptive band that does not fold on itself but lags across another
// loop's band of the slab. @pre as tileAdaptive.
std::vector<BandTriangle> tileMinimalArea(const std::vector<Vec2>& p, const std::vector<Vec2>& q);

}  // namespace divitor::surface
