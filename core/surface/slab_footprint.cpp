#include "core/surface/slab_footprint.h"

#include <algorithm>
#include <cmath>

namespace divitor::surface {

SlabFootprint::SlabFootprint(const contour::Layer& lower, const contour::Layer& upper, double cell) : cell_(cell) {
  contour::Box2 box;
  bool any = false;
  for (const contour::Layer* layer : {&lower, &upper})
    for (const auto& c : layer->contours)
      for (const Vec2 p : c.points) {
        box.add(p);
        any = true;
      }
  if (!any) return;
  origin_ = box.lo - Vec2{2 * cell, 2 * cell};
  w_ = static_cast<int>(std::ceil((box.hi.x - box.lo.x) / cell)) + 5;
  h_ = static_cast<int>(std::ceil((box.hi.y - box.lo.y) / cell)) + 5;
  cells_.assign(static_cast<size_t>(w_) * static_cast<size_t>(h_), 0);
  fill(lower, 1);
  fill(upper, 2);
  markContours(lower);
  markContours(upper);
}

// Cell (i, j) covers [origin + i·cell, origin + (i+1)·cell); it is material when its centre is.
void SlabFootprint::fill(const contour::Layer& layer, uint8_t bit) {
  std::vector<std::vector<double>> rows(static_cast<size_t>(h_));
  for (const auto& c : layer.contours) {
    const size_t n = c.points.size();
    for (size_t i = 0; i < n; ++i) {
      const Vec2 a = c.points[i], b = c.points[(i + 1) % n];
      const double ya = (a.y - origin_.y) / cell_ - 0.5, yb = (b.y - origin_.y) / cell_ - 0.5;
      const int j0 = static_cast<int>(std::ceil(std::min(ya, yb))), j1 = static_cast<int>(std::ceil(std::max(ya, yb))) - 1;
      for (int j = std::max(0, j0); j <= std::min(h_ - 1, j1); ++j) {
        const double t = (j - ya) / (yb - ya);
        rows[static_cast<size_t>(j)].push_back((a.x - origin_.x) / cell_ - 0.5 + t * (b.x - a.x) / cell_);
      }
    }
  }
  for (int j = 0; j < h_; ++j) {
    auto& xs = rows[static_cast<size_t>(j)];
    std::sort(xs.begin(), xs.end());
    for (size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int i0 = std::max(0, static_cast<int>(std::ceil(xs[k])));
      const int i1 = std::min(w_ - 1, static_cast<int>(std::ceil(xs[k + 1])) - 1);
      for (int i = i0; i <= i1; ++i) cells_[static_cast<size_t>(j) * static_cast<size_t>(w_) + static_cast<size_t>(i)] ^= bit;
    }
  }
}

// The cells a contour passes through and their eight neighbours: within about a cell of it.
void SlabFootprint::markContours(const contour::Layer& layer) {
  for (const auto& c : layer.contours) {
    const size_t n = c.points.size();
    for (size_t e = 0; e < n; ++e) {
      const Vec2 a = c.points[e], b = c.points[(e + 1) % n];
      const int steps = std::max(1, static_cast<int>(std::ceil(2 * norm(b - a) / cell_)));
      for (int s = 0; s <= steps; ++s) {
        const Vec2 p = a + (b - a) * (static_cast<double>(s) / steps);
        const int i = static_cast<int>(std::floor((p.x - origin_.x) / cell_));
        const int j = static_cast<int>(std::floor((p.y - origin_.y) / cell_));
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int x = i + di, y = j + dj;
            if (x >= 0 && y >= 0 && x < w_ && y < h_) cells_[static_cast<size_t>(y) * static_cast<size_t>(w_) + static_cast<size_t>(x)] |= 4;
          }
      }
    }
  }
}

bool SlabFootprint::allowed(Vec2 p) const {
  const int i = static_cast<int>(std::floor((p.x - origin_.x) / cell_));
  const int j = static_cast<int>(std::floor((p.y - origin_.y) / cell_));
  if (i < 0 || j < 0 || i >= w_ || j >= h_) return false;  // beyond every contour: air on both layers
  const uint8_t v = cells_[static_cast<size_t>(j) * static_cast<size_t>(w_) + static_cast<size_t>(i)];
  return (v & 4) || ((v & 1) != ((v >> 1) & 1));
}

bool SlabFootprint::covers(Vec2 a, Vec2 b, Vec2 c) const {
  if (cells_.empty()) return true;
  const double longest = std::max({norm(b - a), norm(c - b), norm(a - c)});
  const int n = std::max(1, static_cast<int>(std::ceil(2 * longest / cell_)));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j)
      if (!allowed(a + (b - a) * (static_cast<double>(i) / n) + (c - a) * (static_cast<double>(j) / n))) return false;
  return true;
}

}  // namespace divitor::surface
