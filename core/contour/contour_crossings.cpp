#include "core/contour/contour_crossings.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace divitor::contour {

namespace {

double orient(Vec2 a, Vec2 b, Vec2 c) { return cross(b - a, c - a); }

// Segments that touch at an end point do not count: adjacent segments of one contour.
bool properCross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  return ((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0));
}

struct Segment {
  int contour, index;
};

}  // namespace

std::vector<int> crossingContours(const Layer& layer, double cell) {
  std::unordered_map<long long, std::vector<Segment>> grid;
  auto key = [](long long x, long long y) { return x * 1000003LL + y; };
  for (size_t c = 0; c < layer.contours.size(); ++c) {
    const auto& pts = layer.contours[c].points;
    for (size_t i = 0; i < pts.size(); ++i) {
      const Vec2 a = pts[i], b = pts[(i + 1) % pts.size()];
      const long long x0 = static_cast<long long>(std::floor(std::min(a.x, b.x) / cell));
      const long long x1 = static_cast<long long>(std::floor(std::max(a.x, b.x) / cell));
      const long long y0 = static_cast<long long>(std::floor(std::min(a.y, b.y) / cell));
      const long long y1 = static_cast<long long>(std::floor(std::max(a.y, b.y) / cell));
      for (long long x = x0; x <= x1; ++x)
        for (long long y = y0; y <= y1; ++y) grid[key(x, y)].push_back({static_cast<int>(c), static_cast<int>(i)});
    }
  }
  std::vector<char> bad(layer.contours.size(), 0);
  auto seg = [&](const Segment& s) {
    const auto& pts = layer.contours[static_cast<size_t>(s.contour)].points;
    return std::pair<Vec2, Vec2>{pts[static_cast<size_t>(s.index)], pts[(static_cast<size_t>(s.index) + 1) % pts.size()]};
  };
  for (const auto& [k, list] : grid) {
    for (size_t x = 0; x < list.size(); ++x)
      for (size_t y = x + 1; y < list.size(); ++y) {
        const Segment& s = list[x];
        const Segment& t = list[y];
        if (bad[static_cast<size_t>(s.contour)] && bad[static_cast<size_t>(t.contour)]) continue;
        const auto [a, b] = seg(s);
        const auto [c, d] = seg(t);
        if (properCross(a, b, c, d)) bad[static_cast<size_t>(s.contour)] = bad[static_cast<size_t>(t.contour)] = 1;
      }
  }
  std::vector<int> out;
  for (size_t c = 0; c < bad.size(); ++c)
    if (bad[c]) out.push_back(static_cast<int>(c));
  return out;
}

}  // namespace divitor::contour
