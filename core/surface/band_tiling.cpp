#include "core/surface/band_tiling.h"

#include <algorithm>
#include <cmath>

#include "core/contour/contour.h"
#include "core/mesh/self_intersections.h"
#include "core/surface/adaptive_triangulation.h"
#include "core/surface/optimal_tiling.h"

namespace divitor::surface {

namespace {

// A lagging walk's fans across a swept face make its band 4 to 13 times the minimal area
// in the tilted sweeps; the other bands there stay under about 2.3.
constexpr double kLagRatio = 3;

size_t foldingPairs(const std::vector<Vec2>& p, const std::vector<Vec2>& q, const std::vector<BandTriangle>& triangles,
                    size_t maxPairs) {
  Mesh band;
  for (const Vec2 v : p) band.vertices.push_back({v.x, v.y, 0.0});
  for (const Vec2 v : q) band.vertices.push_back({v.x, v.y, 1.0});
  for (const auto& t : triangles)
    band.triangles.push_back({static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]), static_cast<uint32_t>(t[2])});
  return findSelfIntersections(band, maxPairs).pairs.size();
}

// Starting offsets on Q for the minimal-area tiling: around the nearest point of Q to
// p[0] (all offsets would cost O(m·n²)).
std::vector<int> startsNear(const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
  const int n = static_cast<int>(q.size());
  int nearest = 0;
  for (int j = 1; j < n; ++j)
    if (dot(q[static_cast<size_t>(j)] - p[0], q[static_cast<size_t>(j)] - p[0]) <
        dot(q[static_cast<size_t>(nearest)] - p[0], q[static_cast<size_t>(nearest)] - p[0]))
      nearest = j;
  constexpr int kWindow = 8;
  std::vector<int> out;
  for (int k = -std::min(kWindow, n / 2); k <= std::min(kWindow, (n - 1) / 2); ++k) out.push_back(((nearest + k) % n + n) % n);
  return out;
}

// The minimal-area band from the nearest start, else from a few other starts on P where it
// folds; folds (optional) receives whether the band returned folds.
std::vector<BandTriangle> minimalArea(const std::vector<Vec2>& p, const std::vector<Vec2>& q, bool* foldsOut) {
  const BandPath path = optimalPath(p, 0.0, q, 1.0, startsNear(p, q));
  std::vector<BandTriangle> optimal = bandTriangles(path, static_cast<int>(p.size()), static_cast<int>(q.size()));
  bool folds = bandFolds(p, q, optimal);
  // The minimal-area band depends on where it starts: a few other starts on P (each with
  // the window on Q around its nearest point) for the rare band that still folds; every
  // start on Q (O(m·n²)) would cost a second on a base.
  constexpr int kOtherStarts = 4;
  const int m = static_cast<int>(p.size());
  for (int k = 1; folds && k < kOtherStarts && m >= kOtherStarts; ++k) {
    const int i0 = k * m / kOtherStarts;
    std::vector<Vec2> rotated(p.begin() + i0, p.end());
    rotated.insert(rotated.end(), p.begin(), p.begin() + i0);
    BandPath other = optimalPath(rotated, 0.0, q, 1.0, startsNear(rotated, q));
    other.startP = i0;
    std::vector<BandTriangle> tiled = bandTriangles(other, m, static_cast<int>(q.size()));
    if (!bandFolds(p, q, tiled)) {
      optimal = std::move(tiled);
      folds = false;
    }
  }
  if (foldsOut) *foldsOut = folds;
  return optimal;
}

// A lower bound of any band's area, cheap enough to skip the minimal-area tiling for
// nearly every band: each triangle is at least its projection on the layers (which sum to
// the difference of the loops' areas) and at least half its edge on a loop times height.
double bandAreaBound(const std::vector<Vec2>& p, const std::vector<Vec2>& q, double height) {
  const double across = contour::orientedArea(q) - contour::orientedArea(p);
  const double up = 0.5 * height * (contour::perimeter(p) + contour::perimeter(q));
  return std::sqrt(across * across + up * up);
}

}  // namespace

bool bandFolds(const std::vector<Vec2>& p, const std::vector<Vec2>& q, const std::vector<BandTriangle>& triangles) {
  return foldingPairs(p, q, triangles, 1) > 0;
}

std::vector<BandTriangle> tileBand(const std::vector<Vec2>& p, const std::vector<Vec2>& q, double height, BandFold* fold) {
  if (fold) *fold = BandFold::None;
  std::vector<BandTriangle> adaptive = tileAdaptive(p, q);
  if (p == q) return adaptive;  // a wall under a simple loop cannot fold
  bool folds = true;
  if (bandFolds(p, q, adaptive)) {
    std::vector<BandTriangle> optimal = minimalArea(p, q, &folds);
    if (fold) *fold = folds ? BandFold::Kept : BandFold::Retiled;
    return folds ? adaptive : optimal;
  }
  const double area = bandArea(p, 0, q, height, adaptive);
  if (area <= kLagRatio * bandAreaBound(p, q, height)) return adaptive;
  std::vector<BandTriangle> optimal = minimalArea(p, q, &folds);
  if (folds || area <= kLagRatio * bandArea(p, 0, q, height, optimal)) return adaptive;
  if (fold) *fold = BandFold::Retiled;
  return optimal;
}

std::vector<BandTriangle> tileMinimalArea(const std::vector<Vec2>& p, const std::vector<Vec2>& q) { return minimalArea(p, q, nullptr); }

}  // namespace divitor::surface
