#pragma once
// Area shared by two planar regions, each bounded by closed loops (even-odd: an outer
// boundary with its holes). Scanline integration: on each of many horizontal lines the
// exact inside intervals of both regions are intersected, so the result is exact along x
// and converges with the line spacing along y. Used for the correspondence of contours of
// consecutive slices, where bounding boxes would overlap almost everywhere on a horseshoe,
// and to weigh a division's candidate cuts against its children.
#include <vector>

#include "core/contour/contour.h"
#include "core/geometry/vec.h"

namespace divitor::contour {

using Region = std::vector<const std::vector<Vec2>*>;

// A region's crossings with the scan lines y = (row + ½)·h of one grid shared by every
// region (row any integer), so that it is computed once and overlapped with many: a
// division weighs thousands of cuts against the same children.
class ScanLines {
 public:
  // @pre loops closed, at least 3 points each; h > 0.
  ScanLines(const Region& region, double h);
  // The area both regions cover along the shared lines. @pre the same h.
  double overlap(const ScanLines& other) const;
  const Box2& bounds() const { return bounds_; }

 private:
  double h_ = 0;
  Box2 bounds_;
  int firstRow_ = 0;              // the row of start_[0]
  std::vector<size_t> start_;     // per row from firstRow_, where its crossings begin in xs_ (one more at the end)
  std::vector<double> xs_;        // the crossings' x, row by row, sorted within each row
};

// @pre loops closed, at least 3 points each; lineSpacing > 0.
double overlapArea(const Region& a, const Region& b, double lineSpacing);

// Convenience for two simple polygons.
double overlapArea(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double lineSpacing);

}  // namespace divitor::contour
