#include "core/surface/capping.h"

#include <algorithm>

#include "core/contour/contour.h"
#include "core/mesh/polygon_triangulation.h"

namespace divitor::surface {

std::vector<Triangle> capTriangles(const std::vector<CapLoop>& loops, bool top) {
  std::vector<std::vector<Vec2>> ccwFirst;
  std::vector<uint32_t> ids;
  const bool firstCcw = contour::orientedArea(*loops[0].points) > 0;
  for (size_t l = 0; l < loops.size(); ++l) {
    std::vector<Vec2> pts = *loops[l].points;
    std::vector<uint32_t> li = *loops[l].ids;
    const bool ccw = contour::orientedArea(pts) > 0;
    // The triangulation wants the boundary counter-clockwise and holes clockwise.
    if ((l == 0) != ccw) {
      std::reverse(pts.begin(), pts.end());
      std::reverse(li.begin(), li.end());
    }
    ccwFirst.push_back(std::move(pts));
    ids.insert(ids.end(), li.begin(), li.end());
  }
  std::vector<Triangle> tris = triangulatePolygonWithHoles(ccwFirst, "cap");
  // Counter-clockwise faces point up: right for the top of material bounded by a
  // counter-clockwise contour, flipped for a bottom cap or a hole's own cap.
  const bool flip = top != firstCcw;
  for (Triangle& t : tris) {
    t = {ids[t[0]], ids[t[1]], ids[t[2]]};
    if (flip) std::swap(t[1], t[2]);
  }
  return tris;
}

}  // namespace divitor::surface
