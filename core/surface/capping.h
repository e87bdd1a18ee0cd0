#pragma once
// Caps: the flat faces that close the surface on the first and last layers and wherever
// a contour is born or dies — a polygon-with-holes triangulation of the region the
// contours bound, using their own points only so the cap shares every edge with the
// band on the other side.
#include <cstdint>
#include <vector>

#include "core/geometry/vec.h"
#include "core/mesh/mesh.h"

namespace divitor::surface {

struct CapLoop {
  const std::vector<Vec2>* points = nullptr;
  const std::vector<uint32_t>* ids = nullptr;  // mesh vertex of each point
};

// loops[0] bounds the region (either orientation: an outer contour, or a hole closed on
// its own), loops[1..] are the holes inside it. A top cap closes material below it (the
// faces use each loop edge in the loop's direction), a bottom cap material above.
// @pre loops as for triangulatePolygonWithHoles up to orientation.
// @throws BadInput when the region cannot be triangulated.
std::vector<Triangle> capTriangles(const std::vector<CapLoop>& loops, bool top);

}  // namespace divitor::surface
