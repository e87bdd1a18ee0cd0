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

// Sorted x of the crossings of every loop edge with the lines y = y0 + (row + 0.5)·h.
std::vector<std::vector<double>> crossings(const Region& r, double y0, double h, int rows) {
  std::vector<std::vector<double>> xs(static_cast<size_t>(rows));
  for (const auto* loop : r) {
    const size_t n = loop->size();
    for (size_t i = 0; i < n; ++i) {
      const Vec2 a = (*loop)[i], b = (*loop)[(i + 1) % n];
      const double lo = std::min(a.y, b.y), hi = std::max(a.y, b.y);
      int first = static_cast<int>(std::ceil((lo - y0) / h - 0.5));
      int last = static_cast<int>(std::ceil((hi - y0) / h - 0.5)) - 1;  // half-open [lo, hi)
      first = std::max(first, 0);
      last = std::min(last, rows - 1);
      for (int row = first; row <= last; ++row) {
        const double y = y0 + (row + 0.5) * h;
        xs[static_cast<size_t>(row)].push_back(a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y));
      }
    }
  }
  for (auto& row : xs) std::sort(row.begin(), row.end());
  return xs;
}

// Length of the intersection of two even-odd interval lists.
double sharedLength(const std::vector<double>& a, const std::vector<double>& b) {
  double total = 0;
  size_t i = 0, j = 0;
  while (i + 1 < a.size() && j + 1 < b.size()) {
    const double lo = std::max(a[i], b[j]), hi = std::min(a[i + 1], b[j + 1]);
    if (hi > lo) total += hi - lo;
    if (a[i + 1] < b[j + 1]) i += 2;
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
  double area = 0;
  for (int r = 0; r < rows; ++r) area += sharedLength(xa[static_cast<size_t>(r)], xb[static_cast<size_t>(r)]) * step;
  return area;
}

double overlapArea(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double h) {
  return overlapArea(Region{&a}, Region{&b}, h);
}

}  // namespace divitor::contour
