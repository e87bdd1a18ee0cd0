#pragma once
// Optimal tiling of Fuchs, Kedem & Uselton (1977, "Optimal surface reconstruction from
// planar contours"): the minimal-area band, by dynamic programming over the toroidal
// m×n graph, for each tried starting offset on Q. The reference the adaptive tiler is
// tested against; O(m·n) per offset.
#include <vector>

#include "core/surface/band.h"

namespace divitor::surface {

// offsets: starting indices on Q to try with P starting at 0; empty = all n.
// @pre p, q closed, same orientation, at least 3 points each.
BandPath optimalPath(const std::vector<Vec2>& p, double zp, const std::vector<Vec2>& q, double zq,
                     const std::vector<int>& offsets = {});

}  // namespace divitor::surface
