#include "core/contour/contour.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace divitor::contour {

double orientedArea(const std::vector<Vec2>& loop) {
  double a = 0;
  const size_t n = loop.size();
  for (size_t i = 0; i < n; ++i) a += cross(loop[i], loop[(i + 1) % n]);
  return 0.5 * a;
}

double perimeter(const std::vector<Vec2>& loop) {
  double s = 0;
  for (size_t i = 0; i < loop.size(); ++i) s += norm(loop[(i + 1) % loop.size()] - loop[i]);
  return s;
}

bool insideLoop(const std::vector<Vec2>& loop, Vec2 p) {
  bool in = false;
  const size_t n = loop.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2 a = loop[i], b = loop[j];
    if ((a.y > p.y) != (b.y > p.y)) {
      const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
      if (p.x < x) in = !in;
    }
  }
  return in;
}

void Box2::add(Vec2 p) {
  lo.x = std::min(lo.x, p.x);
  lo.y = std::min(lo.y, p.y);
  hi.x = std::max(hi.x, p.x);
  hi.y = std::max(hi.y, p.y);
}

Box2 boundsOf(const std::vector<Vec2>& loop) {
  Box2 b;
  for (const Vec2 p : loop) b.add(p);
  return b;
}

std::vector<int> childrenOf(const Layer& layer, int index) {
  std::vector<int> out;
  for (size_t i = 0; i < layer.contours.size(); ++i)
    if (layer.contours[i].parent == index) out.push_back(static_cast<int>(i));
  return out;
}

Layer layerFromLoops(std::vector<std::vector<Vec2>> loops, double z) {
  Layer layer;
  layer.z = z;
  const size_t n = loops.size();
  std::vector<double> area(n);
  std::vector<Box2> box(n);
  for (size_t i = 0; i < n; ++i) {
    area[i] = orientedArea(loops[i]);
    box[i] = boundsOf(loops[i]);
  }
  // Smallest enclosing loop = parent; loops do not cross, so one vertex decides containment.
  std::vector<int> parent(n, -1);
  for (size_t i = 0; i < n; ++i) {
    double best = 1e300;
    for (size_t j = 0; j < n; ++j) {
      if (j == i || std::abs(area[j]) <= std::abs(area[i]) || std::abs(area[j]) >= best) continue;
      const Box2& bj = box[j];
      const Box2& bi = box[i];
      if (bi.lo.x < bj.lo.x || bi.lo.y < bj.lo.y || bi.hi.x > bj.hi.x || bi.hi.y > bj.hi.y) continue;
      if (insideLoop(loops[j], loops[i][0])) {
        best = std::abs(area[j]);
        parent[i] = static_cast<int>(j);
      }
    }
  }
  layer.contours.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Contour& c = layer.contours[i];
    // Depth parity decides hole vs outer; orientation is then made to agree with it.
    int depth = 0;
    for (int p = parent[i]; p >= 0; p = parent[static_cast<size_t>(p)]) ++depth;
    c.hole = depth % 2 == 1;
    c.parent = parent[i];
    c.points = std::move(loops[i]);
    if ((area[i] > 0) == c.hole) std::reverse(c.points.begin(), c.points.end());
  }
  return layer;
}

}  // namespace divitor::contour
