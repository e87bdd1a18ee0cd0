#include "core/surface/band_tiling.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/contour/contour.h"
#include "core/mesh/self_intersections.h"
#include "core/mesh/weld.h"
#include "core/surface/adaptive_triangulation.h"
#include "core/surface/optimal_tiling.h"

namespace divitor::surface {

namespace {

// A lagging walk's fans across a swept face make its band 4 to 13 times the minimal area
// in the tilted sweeps; the other bands there stay under about 2.3.
constexpr double kLagRatio = 3;

// The band as a mesh: P at height 0, Q at 1 (band.h indices: P then Q).
Mesh bandMesh(const std::vector<Vec2>& p, const std::vector<Vec2>& q, const std::vector<BandTriangle>& triangles) {
  Mesh band;
  for (const Vec2 v : p) band.vertices.push_back({v.x, v.y, 0.0});
  for (const Vec2 v : q) band.vertices.push_back({v.x, v.y, 1.0});
  for (const auto& t : triangles)
    band.triangles.push_back({static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]), static_cast<uint32_t>(t[2])});
  return band;
}

size_t foldingPairs(const std::vector<Vec2>& p, const std::vector<Vec2>& q, const std::vector<BandTriangle>& triangles,
                    size_t maxPairs) {
  return findSelfIntersections(bandMesh(p, q, triangles), maxPairs).pairs.size();
}

// Moves of one step of a band's path (untangle): the step at `from` taken out and put
// back at `to`. Only the triangles of the steps between the two places change, so a
// move is weighed by the folding pairs those triangles take part in, before and after.
class Untangler {
 public:
  Untangler(const std::vector<Vec2>& p, const std::vector<Vec2>& q, BandPath path)
      : m_(static_cast<int>(p.size())), n_(static_cast<int>(q.size())), path_(std::move(path)),
        mesh_(bandMesh(p, q, bandTriangles(path_, m_, n_))) {
    boxes_.resize(mesh_.triangles.size());
    usable_.resize(mesh_.triangles.size());
    for (size_t k = 0; k < mesh_.triangles.size(); ++k) refresh(k);
  }

  BandPath run() {
    // A band that leans over a shallow face has long triangles whose boxes overlap many
    // others, so weighing a move costs exact tests by the hundred: each band has a budget
    // of weighed moves (the folded bands of the cast family resolve within a few hundred).
    constexpr int kBudget = 3000;
    constexpr int kReach = 2, kShift = 8;  // steps around a folding triangle moved, and how far
    int budget = kBudget;
    SelfIntersections folds = findSelfIntersections(mesh_, kMaxPairs);
    // A zigzag folds a band in a few to a few tens of pairs (3 to 26 in the cast family);
    // hundreds are a band joining the wrong stretches of its loops, which moving steps
    // cannot mend (and would spend the whole budget on): left to the event's other
    // constructions.
    if (folds.truncated) return path_;
    while (!folds.pairs.empty() && budget > 0) {
      std::set<int> movable;
      for (const auto& [a, b] : folds.pairs)
        for (const uint32_t t : {a, b})
          for (int d = -kReach; d <= kReach; ++d) movable.insert(static_cast<int>(t) + d);
      // The first move that removes a pair, nearest moves first (they change the fewest triangles).
      const int steps = static_cast<int>(path_.steps.size());
      bool moved = false;
      for (int d = 1; d <= kShift && !moved && budget > 0; ++d)
        for (auto it = movable.begin(); it != movable.end() && !moved && budget > 0; ++it)
          for (const int to : {*it - d, *it + d}) {
            const int from = *it;
            if (from < 0 || from >= steps || to < 0 || to >= steps) continue;
            if (path_.steps[static_cast<size_t>(to)] == path_.steps[static_cast<size_t>(from)]) continue;
            --budget;
            if (gain(from, to) < 0) {
              apply(from, to);
              moved = true;
              break;
            }
          }
      if (!moved) break;  // no move removes a pair: kept as it is
      folds = findSelfIntersections(mesh_, kMaxPairs);
    }
    return path_;
  }

 private:
  static constexpr size_t kMaxPairs = 100;

  void refresh(size_t k) {
    const Triangle& t = mesh_.triangles[k];
    const Vec3 a = mesh_.vertices[t[0]], b = mesh_.vertices[t[1]], c = mesh_.vertices[t[2]];
    boxes_[k] = {Vec2{std::min({a.x, b.x, c.x}), std::min({a.y, b.y, c.y})}, Vec2{std::max({a.x, b.x, c.x}), std::max({a.y, b.y, c.y})}};
    usable_[k] = !isDegenerateTriangle(a, b, c);
  }

  // The triangles of steps [lo, hi] with the path's steps `steps` (i, j counted from the start).
  void retriangulate(const std::vector<char>& steps, int lo, int hi) {
    int i = path_.startP, j = path_.startQ;
    for (int k = 0; k < lo; ++k) (steps[static_cast<size_t>(k)] == 'p' ? i : j) += 1;
    for (int k = lo; k <= hi; ++k) {
      const uint32_t pi = static_cast<uint32_t>(i % m_), qj = static_cast<uint32_t>(j % n_);
      Triangle& t = mesh_.triangles[static_cast<size_t>(k)];
      if (steps[static_cast<size_t>(k)] == 'p') {
        t = {pi, static_cast<uint32_t>((i + 1) % m_), static_cast<uint32_t>(m_) + qj};
        ++i;
      } else {
        t = {static_cast<uint32_t>(m_) + static_cast<uint32_t>((j + 1) % n_), static_cast<uint32_t>(m_) + qj, pi};
        ++j;
      }
      refresh(static_cast<size_t>(k));
    }
  }

  // Intersecting pairs with at least one triangle in [lo, hi]; near: the triangles that can
  // meet one of them (nearOf).
  long pairsTouching(int lo, int hi, const std::vector<size_t>& near) const {
    long count = 0;
    for (int k = lo; k <= hi; ++k) {
      const size_t a = static_cast<size_t>(k);
      if (!usable_[a]) continue;
      for (const size_t o : near) {
        if ((o >= static_cast<size_t>(lo) && o <= static_cast<size_t>(hi) && o <= a) || !usable_[o]) continue;
        if (apart(boxes_[a], boxes_[o])) continue;
        if (facesIntersect(mesh_, mesh_.triangles[a], mesh_.triangles[o])) ++count;
      }
    }
    return count;
  }

  using Box2 = std::pair<Vec2, Vec2>;
  static bool apart(const Box2& a, const Box2& b) {
    return a.second.x < b.first.x || b.second.x < a.first.x || a.second.y < b.first.y || b.second.y < a.first.y;
  }

  // The triangles whose boxes touch `box`.
  std::vector<size_t> nearOf(const Box2& box) const {
    std::vector<size_t> out;
    for (size_t o = 0; o < boxes_.size(); ++o)
      if (!apart(box, boxes_[o])) out.push_back(o);
    return out;
  }

  static std::vector<char> moved(const std::vector<char>& steps, int from, int to) {
    std::vector<char> out = steps;
    const char s = out[static_cast<size_t>(from)];
    out.erase(out.begin() + from);
    out.insert(out.begin() + to, s);
    return out;
  }

  // The change in intersecting pairs if the step at `from` moved to `to`.
  long gain(int from, int to) {
    const int lo = std::min(from, to), hi = std::max(from, to);
    // Before and after, the triangles of [lo, hi] fan over the same points: a box over
    // those points holds them both ways.
    Box2 box = boxes_[static_cast<size_t>(lo)];
    for (int k = lo; k <= hi; ++k) {
      const Box2& b = boxes_[static_cast<size_t>(k)];
      box = {Vec2{std::min(box.first.x, b.first.x), std::min(box.first.y, b.first.y)},
             Vec2{std::max(box.second.x, b.second.x), std::max(box.second.y, b.second.y)}};
    }
    const std::vector<size_t> near = nearOf(box);
    const long before = pairsTouching(lo, hi, near);
    retriangulate(moved(path_.steps, from, to), lo, hi);
    const long after = pairsTouching(lo, hi, near);
    retriangulate(path_.steps, lo, hi);
    return after - before;
  }

  void apply(int from, int to) {
    path_.steps = moved(path_.steps, from, to);
    retriangulate(path_.steps, std::min(from, to), std::max(from, to));
  }

  int m_, n_;
  BandPath path_;
  Mesh mesh_;
  std::vector<Box2> boxes_;  // in the plane: every triangle spans both heights
  std::vector<char> usable_;                  // not degenerate (findSelfIntersections skips those)
};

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
BandPath minimalArea(const std::vector<Vec2>& p, const std::vector<Vec2>& q, bool* foldsOut) {
  const int m = static_cast<int>(p.size()), n = static_cast<int>(q.size());
  BandPath optimal = optimalPath(p, 0.0, q, 1.0, startsNear(p, q));
  bool folds = bandFolds(p, q, bandTriangles(optimal, m, n));
  // The minimal-area band depends on where it starts: a few other starts on P (each with
  // the window on Q around its nearest point) for the rare band that still folds; every
  // start on Q (O(m·n²)) would cost a second on a base.
  constexpr int kOtherStarts = 4;
  for (int k = 1; folds && k < kOtherStarts && m >= kOtherStarts; ++k) {
    const int i0 = k * m / kOtherStarts;
    std::vector<Vec2> rotated(p.begin() + i0, p.end());
    rotated.insert(rotated.end(), p.begin(), p.begin() + i0);
    BandPath other = optimalPath(rotated, 0.0, q, 1.0, startsNear(rotated, q));
    other.startP = i0;
    if (!bandFolds(p, q, bandTriangles(other, m, n))) {
      optimal = std::move(other);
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

BandPath untangle(const std::vector<Vec2>& p, const std::vector<Vec2>& q, BandPath path) {
  return Untangler(p, q, std::move(path)).run();
}

std::vector<BandTriangle> tileBand(const std::vector<Vec2>& p, const std::vector<Vec2>& q, double height, BandFold* fold) {
  if (fold) *fold = BandFold::None;
  const int m = static_cast<int>(p.size()), n = static_cast<int>(q.size());
  const BandPath walk = adaptivePath(p, q);
  std::vector<BandTriangle> adaptive = bandTriangles(walk, m, n);
  if (p == q) return adaptive;  // a wall under a simple loop cannot fold
  bool folds = true;
  if (bandFolds(p, q, adaptive)) {
    const BandPath optimal = minimalArea(p, q, &folds);
    if (!folds) {
      if (fold) *fold = BandFold::Retiled;
      return bandTriangles(optimal, m, n);
    }
    // Both fold (a contour's sub-pixel zigzag across a band that leans over a shallow
    // face): the adaptive band, closest to the volume, untangled.
    std::vector<BandTriangle> untangled = bandTriangles(untangle(p, q, walk), m, n);
    if (fold) *fold = bandFolds(p, q, untangled) ? BandFold::Kept : BandFold::Untangled;
    return untangled;
  }
  const double area = bandArea(p, 0, q, height, adaptive);
  if (area <= kLagRatio * bandAreaBound(p, q, height)) return adaptive;
  const BandPath optimal = minimalArea(p, q, &folds);
  std::vector<BandTriangle> optimalTriangles = bandTriangles(optimal, m, n);
  if (folds || area <= kLagRatio * bandArea(p, 0, q, height, optimalTriangles)) return adaptive;
  if (fold) *fold = BandFold::Retiled;
  return optimalTriangles;
}

std::vector<BandTriangle> tileMinimalArea(const std::vector<Vec2>& p, const std::vector<Vec2>& q, bool* foldsOut) {
  bool folds = false;
  BandPath path = minimalArea(p, q, &folds);
  if (folds) path = untangle(p, q, std::move(path));
  std::vector<BandTriangle> out = bandTriangles(path, static_cast<int>(p.size()), static_cast<int>(q.size()));
  if (foldsOut) *foldsOut = folds && bandFolds(p, q, out);
  return out;
}

}  // namespace divitor::surface
