#pragma once
// Synthetic contour stacks with known answers: each layer is the zero level set of a 2D
// field (positive inside) sampled on a fine grid and contoured by marching squares, so
// the stacks have the same kind of contours as real slices.
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "core/contour/adaptive_resampling.h"
#include "core/contour/contour.h"
#include "core/contour/marching_squares.h"

namespace divitor::testshapes {

using Field2 = std::function<double(Vec2)>;  // > 0 inside material

inline double disc(Vec2 p, Vec2 c, double r) { return r - norm(p - c); }

// A closed polygon through `corners`, a point about every `step` along each side.
inline std::vector<Vec2> polygonThrough(const std::vector<Vec2>& corners, double step) {
  std::vector<Vec2> out;
  for (size_t c = 0; c < corners.size(); ++c) {
    const Vec2 a = corners[c], b = corners[(c + 1) % corners.size()];
    const int k = std::max(1, static_cast<int>(std::lround(norm(b - a) / step)));
    for (int i = 0; i < k; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / k));
  }
  return out;
}

// Layer z of a field sampled every h mm over [lo, hi]².
inline contour::Layer layerOf(const Field2& f, double z, double lo = -40, double hi = 40, double h = 0.25) {
  const int n = static_cast<int>(std::lround((hi - lo) / h)) + 1;
  std::vector<float> v(static_cast<size_t>(n) * static_cast<size_t>(n));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) v[static_cast<size_t>(j * n + i)] = static_cast<float>(f({lo + i * h, lo + j * h}));
  auto loops = contour::isoContours(contour::GreyImage{v.data(), n, n}, 0.0);
  for (auto& l : loops)
    for (Vec2& p : l) p = {lo + p.x * h, lo + p.y * h};
  contour::Layer layer = contour::layerFromLoops(std::move(loops), z);
  const contour::ResamplingOptions r{0.02, 0.3, 1.5, 0.4, 8};
  for (auto& c : layer.contours) c.points = contour::resampleAdaptive(c.points, r);
  return layer;
}

// Layers z = z0, z0+dz, ... (count of them) of a field that depends on z.
inline contour::Container stackOf(const std::function<double(Vec2, double)>& f, int count, double z0 = 0, double dz = 1) {
  contour::Container c;
  for (int k = 0; k < count; ++k) {
    const double z = z0 + k * dz;
    c.layers.push_back(layerOf([&](Vec2 p) { return f(p, z); }, z));
  }
  return c;
}

// Trapezoid-rule volume of the stack from exact cross-section areas: what a ruled surface
// between consecutive layers encloses for prisms, and close to it otherwise.
inline double trapezoidVolume(const std::function<double(double)>& area, int count, double z0 = 0, double dz = 1) {
  double v = 0;
  for (int k = 0; k + 1 < count; ++k) v += 0.5 * dz * (area(z0 + k * dz) + area(z0 + (k + 1) * dz));
  return v;
}

}  // namespace divitor::testshapes
