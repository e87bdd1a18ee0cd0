#include "core/surface/capping.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/contour/contour.h"
#include "core/mesh/polygon_triangulation.h"

namespace divitor::surface {

namespace {

// A point that lies on the straight line through its neighbours up to rounding (the
// points of a division chord, interpolated in floating point). Exactly collinear points
// the triangulation handles itself; nearly collinear ones it would clip as ears of almost
// zero area, which flip and cross their neighbours once the mesh is moved to patient space.
bool nearlyStraight(Vec2 a, Vec2 p, Vec2 b) {
  const Vec2 u = p - a, v = b - p;
  return dot(u, v) > 0 && std::abs(cross(u, v)) <= 1e-9 * norm(u) * norm(v);
}

// Triangulates the loops without their nearly straight points, then fans each run of such
// points into the triangle that took the edge between the run's ends: every loop edge is
// kept and no triangle has three points on one line.
std::vector<Triangle> triangulateKeepingStraightRuns(const std::vector<std::vector<Vec2>>& loops) {
  std::vector<std::vector<Vec2>> reduced(loops.size());
  std::vector<uint32_t> reducedToFull;  // index in the reduced concatenation -> full index
  struct Run {
    uint32_t from, to;            // full indices of the kept ends
    std::vector<uint32_t> inner;  // full indices of the dropped points, in loop order
  };
  std::vector<Run> runs;
  uint32_t base = 0;
  for (size_t l = 0; l < loops.size(); ++l) {
    const auto& loop = loops[l];
    const size_t n = loop.size();
    std::vector<char> keep(n, 1);
    size_t kept = n;
    for (size_t i = 0; i < n; ++i)
      if (nearlyStraight(loop[(i + n - 1) % n], loop[i], loop[(i + 1) % n])) {
        keep[i] = 0;
        --kept;
      }
    if (kept < 3) std::fill(keep.begin(), keep.end(), static_cast<char>(1));
    size_t start = 0;
    while (!keep[start]) ++start;
    for (size_t s = 0; s < n; ++s) {
      const size_t i = (start + s) % n;
      if (!keep[i]) continue;
      reduced[l].push_back(loop[i]);
      reducedToFull.push_back(base + static_cast<uint32_t>(i));
      Run run{base + static_cast<uint32_t>(i), 0, {}};
      size_t j = (i + 1) % n;
      for (; !keep[j]; j = (j + 1) % n) run.inner.push_back(base + static_cast<uint32_t>(j));
      run.to = base + static_cast<uint32_t>(j);
      if (!run.inner.empty()) runs.push_back(std::move(run));
    }
    base += static_cast<uint32_t>(n);
  }
  std::vector<Triangle> tris = triangulatePolygonWithHoles(reduced, "cap");
  for (Triangle& t : tris)
    for (uint32_t& v : t) v = reducedToFull[v];
  if (runs.empty()) return tris;
  auto key = [](uint32_t a, uint32_t b) { return (static_cast<uint64_t>(a) << 32) | b; };
  std::unordered_map<uint64_t, size_t> owner;
  auto index = [&](size_t t) {
    for (size_t k = 0; k < 3; ++k) owner[key(tris[t][k], tris[t][(k + 1) % 3])] = t;
  };
  for (size_t t = 0; t < tris.size(); ++t) index(t);
  for (const Run& run : runs) {
    const auto it = owner.find(key(run.from, run.to));
    if (it == owner.end()) continue;  // cannot happen for a valid triangulation of the loops
    const size_t t = it->second;
    owner.erase(it);
    Triangle tri = tris[t];
    for (int turn = 0; turn < 2 && tri[0] != run.from; ++turn) tri = {tri[1], tri[2], tri[0]};
    const uint32_t w = tri[2];
    uint32_t prev = run.from;
    tris[t] = {prev, run.inner[0], w};
    index(t);
    prev = run.inner[0];
    for (size_t k = 1; k <= run.inner.size(); ++k) {
      const uint32_t nextPoint = k < run.inner.size() ? run.inner[k] : run.to;
      tris.push_back({prev, nextPoint, w});
      index(tris.size() - 1);
      prev = nextPoint;
    }
  }
  return tris;
}

}  // namespace

std::vector<Triangle> capTriangles(const std::vector<CapLoop>& loops, bool top) {
  std::vector<std::vector<Vec2>> ccwFirst;
  std::vector<uint32_t> ids;
  const bool firstCcw = contour::orientedArea(*loops[0].points) > 0;
  for (size_t l = 0; l < loops.size(); ++l) {
    std::vector<Vec2> pts = *loops[l].points;
    std::vector<uint32_t> li = *loops[l].ids;
    const bool ccw = contour::orientedArea(pts) > 0;
    // The triangulation wants the boundary counter-clockwise and holes clockwise.
    if ((l == 0) != ccw) {
      std::reverse(pts.begin(), pts.end());
      std::reverse(li.begin(), li.end());
    }
    ccwFirst.push_back(std::move(pts));
    ids.insert(ids.end(), li.begin(), li.end());
  }
  std::vector<Triangle> tris = triangulateKeepingStraightRuns(ccwFirst);
  // Counter-clockwise faces point up: right for the top of material bounded by a
  // counter-clockwise contour, flipped for a bottom cap or a hole's own cap.
  const bool flip = top != firstCcw;
  for (Triangle& t : tris) {
    t = {ids[t[0]], ids[t[1]], ids[t[2]]};
    if (flip) std::swap(t[1], t[2]);
  }
  return tris;
}

}  // namespace divitor::surface
