#include "core/surface/band.h"

namespace divitor::surface {

std::vector<BandTriangle> bandTriangles(const BandPath& path, int m, int n) {
  std::vector<BandTriangle> out;
  out.reserve(path.steps.size());
  int i = path.startP, j = path.startQ;
  for (const char s : path.steps) {
    const int pi = i % m, qj = j % n;
    if (s == 'p') {
      out.push_back({pi, (pi + 1) % m, m + qj});
      ++i;
    } else {
      out.push_back({m + (qj + 1) % n, m + qj, pi});
      ++j;
    }
  }
  return out;
}

double bandArea(const std::vector<Vec2>& p, double zp, const std::vector<Vec2>& q, double zq,
                const std::vector<BandTriangle>& triangles) {
  const int m = static_cast<int>(p.size());
  auto at = [&](int k) {
    return k < m ? Vec3{p[static_cast<size_t>(k)].x, p[static_cast<size_t>(k)].y, zp}
                 : Vec3{q[static_cast<size_t>(k - m)].x, q[static_cast<size_t>(k - m)].y, zq};
  };
  double area = 0;
  for (const auto& t : triangles) area += 0.5 * norm(cross(at(t[1]) - at(t[0]), at(t[2]) - at(t[0])));
  return area;
}

}  // namespace divitor::surface
