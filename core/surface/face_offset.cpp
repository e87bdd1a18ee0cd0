#include "core/surface/face_offset.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace divitor::surface {

double faceOffset(const Volume& v, const GreyLevels& levels, const contour::Region& region, double z, int direction) {
  const double sx = v.spacing.x, sy = v.spacing.y, sz = v.spacing.z;
  const int k = static_cast<int>(std::lround(z / sz));
  const int kt = k + (direction > 0 ? 1 : -1);
  if (k < 0 || k >= v.size[2] || region.empty()) return 0;
  const bool beyondInside = kt >= 0 && kt < v.size[2];
  contour::Box2 box;
  for (const auto* loop : region)
    for (const Vec2 p : *loop) box.add(p);
  const int j0 = std::max(0, static_cast<int>(std::ceil(box.lo.y / sy)));
  const int j1 = std::min(v.size[1] - 1, static_cast<int>(std::floor(box.hi.y / sy)));
  const double range = levels.material - levels.air;
  double sum = 0;
  size_t count = 0;
  std::vector<double> xs;
  for (int j = j0; j <= j1; ++j) {
    const double y = j * sy;
    xs.clear();
    for (const auto* loop : region) {
      const size_t n = loop->size();
      for (size_t i = 0; i < n; ++i) {
        const Vec2 a = (*loop)[i], b = (*loop)[(i + 1) % n];
        if ((a.y > y) != (b.y > y)) xs.push_back(a.x + (y - a.y) * (b.x - a.x) / (b.y - a.y));
      }
    }
    std::sort(xs.begin(), xs.end());
    for (size_t s = 0; s + 1 < xs.size(); s += 2) {
      const int i0 = std::max(0, static_cast<int>(std::ceil(xs[s] / sx)));
      const int i1 = std::min(v.size[0] - 1, static_cast<int>(std::floor(xs[s + 1] / sx)));
      for (int i = i0; i <= i1; ++i) {
        const double here = v.at(i, j, k);
        const double beyond = beyondInside ? v.at(i, j, kt) : levels.air;
        if (!(here > levels.iso) || beyond > levels.iso) continue;
        const double f = (here - levels.air) / range + (beyond - levels.air) / range - 0.5;
        sum += std::clamp(f, 0.0, 1.0);
        ++count;
      }
    }
  }
  if (count == 0) return 0;
  return std::clamp(sum / static_cast<double>(count), 0.05, 0.95) * sz;
}

}  // namespace divitor::surface
