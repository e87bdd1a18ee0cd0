#include "core/contour/polygon_overlap.h"

#include <algorithm>
#include <cmath>

#include "core/contour/contour.h"

namespace divitor::contour {

namespace {

Box2 boundsOfRegion(const Region& r) {
  Box2 b;
  for (const auto* loop : r)
    for (const Vec2 p : *loop) b.add(p);
  return b;
}

// The crossings (row, x) of every loop edge with the lines y = y0 + (row + 0.5)·h, sorted
// by row then x: one flat array, so no allocation per line.
struct Crossing {
  int row;
  double x;
  bool operator<(const Crossing& o) const { return row != o.row ? row < o.row : x < o.x; }
};

std::vector<Crossing> crossings(const Region& r, double y0, double h, int rows) {
  std::vector<Crossing> xs;
  for (const auto* loop : r) {
    const size_t n = loop->size();
    for (size_t i = 0; i < n; ++i) {
      const Vec2 a = (*loop)[i], b = (*loop)[(i + 1) % n];
      const double lo = std::min(a.y, b.y), hi = std::max(a.y, b.y);
      const int first = std::max(static_cast<int>(std::ceil((lo - y0) / h - 0.5)), 0);
      const int last = std::min(static_cast<int>(std::ceil((hi - y0) / h - 0.5)) - 1, rows - 1);  // half-open [lo, hi)
      for (int row = first; row <= last; ++row) {
        const double y = y0 + (row + 0.5) * h;
        xs.push_back({row, a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y)});
      }
    }
  }
  std::sort(xs.begin(), xs.end());
  return xs;
}

// Length of the intersection of two even-odd interval lists on one line.
double sharedLength(const Crossing* a, size_t na, const Crossing* b, size_t nb) {
  double total = 0;
  size_t i = 0, j = 0;
  while (i + 1 < na && j + 1 < nb) {
    const double lo = std::max(a[i].x, b[j].x), hi = std::min(a[i + 1].x, b[j + 1].x);
    if (hi > lo) total += hi - lo;
    if (a[i + 1].x < b[j + 1].x) i += 2;
    else j += 2;
  }
  return total;
}

}  // namespace

double overlapArea(const Region& a, const Region& b, double h) {
  const Box2 ba = boundsOfRegion(a), bb = boundsOfRegion(b);
  if (!ba.overlaps(bb)) return 0;
  const double y0 = std::max(ba.lo.y, bb.lo.y), y1 = std::min(ba.hi.y, bb.hi.y);
  const int rows = std::max(1, static_cast<int>(std::ceil((y1 - y0) / h)));
  const double step = (y1 - y0) / rows;
  if (step <= 0) return 0;
  const auto xa = crossings(a, y0, step, rows), xb = crossings(b, y0, step, rows);
  double length = 0;
  size_t i = 0, j = 0;
  while (i < xa.size() && j < xb.size()) {
    const int row = std::max(xa[i].row, xb[j].row);
    while (i < xa.size() && xa[i].row < row) ++i;
    while (j < xb.size() && xb[j].row < row) ++j;
    size_t i1 = i, j1 = j;
    while (i1 < xa.size() && xa[i1].row == row) ++i1;
    while (j1 < xb.size() && xb[j1].row == row) ++j1;
    if (i1 > i && j1 > j) length += sharedLength(&xa[i], i1 - i, &xb[j], j1 - j);
    if (i1 == i && j1 == j) break;
    if (i1 > i && j1 > j) { i = i1; j = j1; }
  }
  return length * step;
}

double overlapArea(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double h) {
  return overlapArea(Region{&a}, Region{&b}, h);
}

}  // namespace divitor::contour
