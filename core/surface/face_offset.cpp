#include "core/surface/face_offset.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace divitor::surface {

namespace {

// Where the face crosses column (i, j), in slices beyond layer k towards kt: the box
// model's f_k + f_kt − 1/2, not clamped (negative below the layer's voxel centre).
double columnOffset(const Volume& v, const GreyLevels& levels, int i, int j, int k, int kt) {
  const double range = levels.material - levels.air;
  const double here = v.at(i, j, k), beyond = kt >= 0 && kt < v.size[2] ? v.at(i, j, kt) : levels.air;
  return (here - levels.air) / range + (beyond - levels.air) / range - 0.5;
}

// The peak of the parabola through three samples at −1, 0, +1: its position (within half a
// sample of 0) and how much higher than the middle sample it is.
std::pair<double, double> parabolaPeak(double below, double middle, double above) {
  const double curvature = below - 2 * middle + above;
  if (curvature >= 0) return {0, 0};  // not a peak: keep the sample
  const double at = std::clamp(0.5 * (below - above) / curvature, -0.5, 0.5);
  return {at, -0.25 * (below - above) * at};
}

}  // namespace

FaceEstimate faceEstimate(const Volume& v, const GreyLevels& levels, const contour::Region& region, double z,
                          int direction) {
  const double sx = v.spacing.x, sy = v.spacing.y, sz = v.spacing.z;
  const int k = static_cast<int>(std::lround(z / sz));
  const int kt = k + (direction > 0 ? 1 : -1);
  if (k < 0 || k >= v.size[2] || region.empty()) return {};
  const bool beyondInside = kt >= 0 && kt < v.size[2];
  contour::Box2 box;
  for (const auto* loop : region)
    for (const Vec2 p : *loop) box.add(p);
  const int j0 = std::max(0, static_cast<int>(std::ceil(box.lo.y / sy)));
  const int j1 = std::min(v.size[1] - 1, static_cast<int>(std::floor(box.hi.y / sy)));
  double sum = 0, best = -1;
  size_t count = 0;
  int bi = 0, bj = 0;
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
        if (!(v.at(i, j, k) > levels.iso) || (beyondInside && v.at(i, j, kt) > levels.iso)) continue;
        const double f = std::clamp(columnOffset(v, levels, i, j, k, kt), 0.0, 1.0);
        sum += f;
        ++count;
        if (f > best) best = f, bi = i, bj = j;
      }
    }
  }
  if (count == 0) return {};
  const auto kept = [sz](double f) { return std::clamp(f, 0.05, 0.95) * sz; };
  const double mean = sum / static_cast<double>(count);
  if (best < mean + kSummitRise) return {kept(mean), std::nullopt, 0};
  // Between the columns: the peak of the parabolas through the best column's neighbours
  // (a dome is locally one), else the apex is off by up to half a pixel each way.
  const auto along = [&](int di, int dj) {
    const int ia = bi - di, ja = bj - dj, ib = bi + di, jb = bj + dj;
    if (ia < 0 || ja < 0 || ib >= v.size[0] || jb >= v.size[1]) return std::pair{0.0, 0.0};
    return parabolaPeak(columnOffset(v, levels, ia, ja, k, kt), best, columnOffset(v, levels, ib, jb, k, kt));
  };
  const auto [dx, riseX] = along(1, 0);
  const auto [dy, riseY] = along(0, 1);
  return {kept(mean), Vec2{(bi + dx) * sx, (bj + dy) * sy}, kept(best + riseX + riseY)};
}

}  // namespace divitor::surface
