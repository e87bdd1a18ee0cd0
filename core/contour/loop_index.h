#pragma once
// Distance to the nearest loop edge and the even-odd inside test against a set of loops,
// with the edges bucketed in a uniform grid: the medial axis asks both for thousands of
// Voronoi vertices, where a scan of every edge was most of a complex division's time.
// Exact: the same answers as distanceToLoops (medial_axis.h) and insideLoop (contour.h).
#include <cstdint>
#include <vector>

#include "core/contour/contour.h"

namespace divitor::contour {

class LoopIndex {
 public:
  // @pre loops closed, at least 3 points each.
  explicit LoopIndex(const std::vector<std::vector<Vec2>>& loops);
  double distance(Vec2 p) const;
  // Inside an odd number of the loops (an outer boundary and its holes: the region).
  bool inside(Vec2 p) const;

 private:
  struct Edge {
    Vec2 a, b;  // loop[i], loop[i + 1]
  };
  int column(double x) const;
  int row(double y) const;
  template <typename Visit>
  void forCell(int i, int j, Visit visit) const;

  std::vector<Edge> edges_;
  Box2 box_;
  double cell_ = 1;
  int columns_ = 0, rows_ = 0;
  std::vector<uint32_t> start_, items_;  // per cell (row-major), its edges: items_[start_[c] .. start_[c + 1])
};

}  // namespace divitor::contour
