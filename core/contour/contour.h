#pragma once
// The method's container → layer → contour → point structure: one Layer per CT slice,
// each holding the closed iso-contours of that slice with their nesting.
#include <vector>

#include "core/geometry/vec.h"

namespace divitor::contour {

// A closed polyline in the slice plane, millimetres, no repeated closing point.
// Outer boundaries (material inside) run counter-clockwise, holes clockwise.
struct Contour {
  std::vector<Vec2> points;
  bool hole = false;
  int parent = -1;  // index in Layer::contours of the smallest enclosing contour, -1 at top level
};

struct Layer {
  double z = 0;  // slice position along the stacking axis, mm
  std::vector<Contour> contours;
};

struct Container {
  std::vector<Layer> layers;  // increasing z
};

// Signed area (shoelace), positive counter-clockwise.
double orientedArea(const std::vector<Vec2>& loop);
double perimeter(const std::vector<Vec2>& loop);

// Even-odd point-in-polygon (crossing number).
// @pre loop has at least 3 points.
bool insideLoop(const std::vector<Vec2>& loop, Vec2 p);

struct Box2 {
  Vec2 lo{1e300, 1e300}, hi{-1e300, -1e300};
  void add(Vec2 p);
  bool overlaps(const Box2& b) const { return lo.x <= b.hi.x && b.lo.x <= hi.x && lo.y <= b.hi.y && b.lo.y <= hi.y; }
};
Box2 boundsOf(const std::vector<Vec2>& loop);

// Indices of the direct children (holes of an outer, islands of a hole) of contour `index`.
std::vector<int> childrenOf(const Layer& layer, int index);

// Sets `hole` from the orientation and `parent` from containment for loops that do not
// cross each other (iso-contours of one image never do).
// @pre every loop has at least 3 points and non-zero area.
Layer layerFromLoops(std::vector<std::vector<Vec2>> loops, double z);

}  // namespace divitor::contour
