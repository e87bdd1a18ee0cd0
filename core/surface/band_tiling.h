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

// Retiled: by minimal area; Untangled: the minimal-area band folds too, the adaptive one
// is untangled (untangle) and folds no more; Kept: it still folds.
enum class BandFold { None, Retiled, Untangled, Kept };

// height: the distance between P's layer and Q's, which the areas are measured at.
// @pre as tileAdaptive, height > 0. @post as tileAdaptive; the adaptive band unless it
//      folds or lags (three times the minimal area) and the minimal-area band does not
//      fold; a folding adaptive band whose minimal-area band folds too is untangled, so
//      what is returned folds only where untangle could not resolve it (Kept).
//      fold (optional) receives which happened (a lagging band retiled: Retiled).
std::vector<BandTriangle> tileBand(const std::vector<Vec2>& p, const std::vector<Vec2>& q, double height,
                                   BandFold* fold = nullptr);

// The minimal-area band (from the first start on P whose band does not fold, else the
// first, untangled): for an adaptive band that does not fold on itself but lags across
// another loop's band of the slab. @pre as tileAdaptive. folds (optional): whether the
// band returned still folds (then the caller keeps what it had).
std::vector<BandTriangle> tileMinimalArea(const std::vector<Vec2>& p, const std::vector<Vec2>& q, bool* folds = nullptr);

// Where a contour zigzags within a pixel (scanner noise on a shallow face) across a band
// that leans several millimetres in one slab, the cross-section of any band running
// straight through the zigzag turns back on itself and the band folds, whichever of the
// two tilings. The band's path is repaired move by move: a move takes one step of the
// path (within two steps of a folding triangle) and puts it back up to eight steps away,
// which changes only the triangles in between; the first move (nearest first) that
// lowers the number of intersecting pairs is made, until none is left, no move lowers
// it, or the band's budget of weighed moves (3000) is spent. A band folding in 100 pairs
// or more is returned as it is (not a zigzag: a band across the wrong stretches).
// @pre as tileAdaptive; path a band of p and q (band.h).
// @post a band of p and q (m+n triangles, each loop edge once) with never more
//       intersecting triangle pairs than path's.
BandPath untangle(const std::vector<Vec2>& p, const std::vector<Vec2>& q, BandPath path);

}  // namespace divitor::surface
