#pragma once
// Which tiling a band gets. The adaptive walk (adaptive_triangulation.h) looks only a few
// points ahead on Q, so where Q has a pocket longer than that look-ahead (a slit between
// two crowns about to separate, opening into a cavity, above a contour without one) it
// lags at the pocket's mouth, then catches up across the pocket: the band twists across a
// whole crown and folds through itself. A band that folds is tiled again by the
// minimal-area tiling (optimal_tiling.h), which is global and does not lag. Where a face
// nearly parallel to the layers sweeps across a tilted cast, a contour moves out several
// millimetres in one slab; the walk can lag there without folding and end in a long fan
// across the face: a band whose area is many times the minimal-area band's is tiled
// again too.
#include <vector>

#include "core/surface/band.h"

namespace divitor::surface {

// Two triangles of the band meet other than along the edges and corners they share, with
// P on one plane and Q on a parallel one (any heights: an affine map keeps intersections).
bool bandFolds(const std::vector<Vec2>& p, const std::vector<Vec2>& q, const std::vector<BandTriangle>& triangles);

enum class BandFold { None, Retiled, Kept };  // Kept: the minimal-area band folds too

// height: the distance between P's layer and Q's, which the areas are measured at.
// @pre as tileAdaptive, height > 0. @post as tileAdaptive; the adaptive band unless it
//      folds or lags (three times the minimal area) and the minimal-area band does not
//      fold. fold (optional) receives which happened (a lagging band retiled: Retiled).
std::vector<BandTriangle> tileBand(const std::vector<Vec2>& p, const std::vector<Vec2>& q, double height,
                                   BandFold* fold = nullptr);

// The minimal-area band (from the first start on P whose band does not fold, else the
// first): for an adaptive band that does not fold on itself but lags across another
// loop's band of the slab. @pre as tileAdaptive.
std::vector<BandTriangle> tileMinimalArea(const std::vector<Vec2>& p, const std::vector<Vec2>& q);

}  // namespace divitor::surface
