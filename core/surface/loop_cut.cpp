#include "core/surface/loop_cut.h"

#include <algorithm>
#include <cmath>

#include "core/contour/medial_axis.h"
#include "core/contour/polygon_overlap.h"

namespace divitor::surface {

namespace {

double orient(Vec2 a, Vec2 b, Vec2 c) { return cross(b - a, c - a); }

bool segmentsCross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0)) && o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0;
}

bool crossesLoop(const std::vector<Vec2>& loop, Vec2 a, Vec2 b, int skipA, int skipB) {
  const int n = static_cast<int>(loop.size());
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n;
    if (k == skipA || k1 == skipA || k == skipB || k1 == skipB) continue;
    if (segmentsCross(a, b, loop[static_cast<size_t>(k)], loop[static_cast<size_t>(k1)])) return true;
  }
  return false;
}

// The chord, less `margin` at each end (where children come close to the father it
// starts on), crosses a child's boundary: a cheap test before the overlap areas that
// measure how much it cuts off.
bool crossesChildren(Vec2 a, Vec2 b, const std::vector<int>& children, const ChildRegions& regions, double margin) {
  const double len = norm(b - a);
  if (len <= 4 * margin) return false;
  const Vec2 u = (b - a) * (1.0 / len);
  const Vec2 a2 = a + u * (2 * margin), b2 = b - u * (2 * margin);
  for (const int c : children)
    for (const auto* loop : regions[static_cast<size_t>(c)])
      if (crossesLoop(*loop, a2, b2, -1, -1)) return true;
  return false;
}

// The chord leaves loop point i less than kMinCorner off one of the loop's edges there: the
// part on that side gets a needle (1°, 6 um wide on a tilted phantom's merge) whose two
// sides walk to different points of the child, and its band folds. Only needles: long
// chords across the base leave it 5–15° off and are often the best cut there.
bool grazesAt(const std::vector<Vec2>& loop, int i, Vec2 towards) {
  constexpr double kMinCorner = 5.0 * 3.14159265358979323846 / 180.0;
  const int n = static_cast<int>(loop.size());
  const Vec2 a = loop[static_cast<size_t>(i)], u = towards - a;
  for (const int k : {(i + n - 1) % n, (i + 1) % n}) {
    const Vec2 e = loop[static_cast<size_t>(k)] - a;
    if (std::atan2(std::abs(cross(u, e)), dot(u, e)) < kMinCorner) return true;
  }
  return false;
}

}  // namespace

bool chordInside(const std::vector<Vec2>& loop, int i, int j, const std::vector<const std::vector<Vec2>*>& obstacles) {
  const Vec2 a = loop[static_cast<size_t>(i)], b = loop[static_cast<size_t>(j)];
  if (grazesAt(loop, i, b) || grazesAt(loop, j, a)) return false;  // O(1): before the O(n) tests
  if (crossesLoop(loop, a, b, i, j)) return false;
  for (const auto* o : obstacles)
    if (crossesLoop(*o, a, b, -1, -1)) return false;
  const Vec2 mid = (a + b) * 0.5;
  if (!contour::insideLoop(loop, mid)) return false;
  // A chord along the boundary (e.g. on an earlier cut) would give an edge to three faces.
  if (contour::distanceToLoops({loop}, mid) < 1e-3 * norm(b - a)) return false;
  for (const auto* o : obstacles)
    if (contour::insideLoop(*o, mid)) return false;
  return true;
}

namespace {

// Splits `loop` at positions a and b along the polyline a → corners → b, subdivided at about
// `spacing`; the new points are appended to `points` (the corners among them).
std::pair<IndexLoop, IndexLoop> cutAlong(const IndexLoop& loop, int a, int b, const std::vector<Vec2>& corners,
                                         std::vector<Vec2>& points, double spacing) {
  const int n = static_cast<int>(loop.size());
  std::vector<Vec2> path{points[static_cast<size_t>(loop[static_cast<size_t>(a)])]};
  path.insert(path.end(), corners.begin(), corners.end());
  path.push_back(points[static_cast<size_t>(loop[static_cast<size_t>(b)])]);
  std::vector<int> chord;  // interior cut points from a to b
  for (size_t leg = 0; leg + 1 < path.size(); ++leg) {
    const Vec2 p = path[leg], q = path[leg + 1];
    const int steps = std::max(1, static_cast<int>(std::lround(norm(q - p) / spacing)));
    const int last = leg + 2 < path.size() ? steps : steps - 1;  // a corner is a cut point, b is not
    for (int s = 1; s <= last; ++s) {
      chord.push_back(static_cast<int>(points.size()));
      points.push_back(p + (q - p) * (static_cast<double>(s) / steps));
    }
  }
  IndexLoop first, second;
  for (int k = a;; k = (k + 1) % n) {
    first.push_back(loop[static_cast<size_t>(k)]);
    if (k == b) break;
  }
  first.insert(first.end(), chord.rbegin(), chord.rend());  // back from b to a
  for (int k = b;; k = (k + 1) % n) {
    second.push_back(loop[static_cast<size_t>(k)]);
    if (k == a) break;
  }
  second.insert(second.end(), chord.begin(), chord.end());  // from a to b
  return {first, second};
}

// Positions a and b of the piece leave at least one point between them on either side.
bool splittable(const IndexLoop& piece, int a, int b) {
  const int n = static_cast<int>(piece.size()), gap = std::abs(a - b);
  return a != b && std::min(gap, n - gap) >= 2;
}

// The cut into `parts` separates the children: each lies in one part but for at most
// cutLength × strayWidth of its area, and both parts hold some; else nullopt, with the
// cut's new points (from `before` on) taken back off `points`.
std::optional<SeparatingCut> separatingOrNone(std::pair<IndexLoop, IndexLoop> parts, std::vector<Vec2>& points, size_t before,
                                              const std::vector<int>& children, const ChildRegions& regions,
                                              double lineSpacing, double strayWidth, double cutLength,
                                              const std::vector<double>* whole) {
  auto& [first, second] = parts;
  const std::vector<std::vector<Vec2>> loops{pointsOf(first, points), pointsOf(second, points)};
  std::vector<const contour::ScanLines*> childScans;
  for (const int c : children) childScans.push_back(&regions.scans[static_cast<size_t>(c)]);
  std::vector<double> stray;
  const std::vector<int> side = partOfChildren(loops, childScans, lineSpacing, &stray, whole);
  const double allowed = cutLength * std::max(strayWidth, 1e-6 * lineSpacing);
  SeparatingCut cut{std::move(first), std::move(second), {}, {}};
  for (size_t c = 0; c < children.size(); ++c) {
    if (side[c] == 0) cut.firstChildren.push_back(children[c]);
    else if (side[c] == 1) cut.secondChildren.push_back(children[c]);
  }
  if (std::any_of(stray.begin(), stray.end(), [&](double s) { return s > allowed; }) || cut.firstChildren.empty() ||
      cut.secondChildren.empty() || cut.firstChildren.size() + cut.secondChildren.size() != children.size()) {
    points.resize(before);
    return std::nullopt;
  }
  return cut;
}

}  // namespace

std::pair<IndexLoop, IndexLoop> cutLoop(const IndexLoop& loop, int a, int b, std::vector<Vec2>& points, double spacing) {
  return cutAlong(loop, a, b, {}, points, spacing);
}

std::pair<IndexLoop, IndexLoop> cutLoopVia(const IndexLoop& loop, int a, int b, Vec2 bend, std::vector<Vec2>& points,
                                           double spacing) {
  return cutAlong(loop, a, b, {bend}, points, spacing);
}

bool legClear(const std::vector<Vec2>& poly, int i, Vec2 bend, const std::vector<const std::vector<Vec2>*>& obstacles,
              const std::vector<int>& children, const ChildRegions& regions, double margin) {
  const Vec2 a = poly[static_cast<size_t>(i)];
  const double len = norm(bend - a);
  if (len <= 4 * margin || grazesAt(poly, i, bend)) return false;
  if (crossesLoop(poly, a, bend, i, -1)) return false;
  for (const auto* o : obstacles)
    if (crossesLoop(*o, a, bend, -1, -1)) return false;
  const Vec2 a2 = a + (bend - a) * (2 * margin / len);
  for (const int c : children)
    for (const auto* loop : regions[static_cast<size_t>(c)])
      if (crossesLoop(*loop, a2, bend, -1, -1)) return false;
  return true;
}

std::optional<SeparatingCut> trySeparatingBentCut(const IndexLoop& piece, int a, int b, Vec2 bend, std::vector<Vec2>& points,
                                                  const std::vector<int>& children, const ChildRegions& regions,
                                                  double chordSpacing, double lineSpacing, double strayWidth,
                                                  CutBudget* budget, const std::vector<double>* whole) {
  if (!splittable(piece, a, b)) return std::nullopt;
  const std::vector<Vec2> poly = pointsOf(piece, points);
  const Vec2 pa = poly[static_cast<size_t>(a)], pb = poly[static_cast<size_t>(b)];
  // The legs must not cross each other's side: a turn of at least the needle angle at the bend.
  if (std::abs(cross(pa - bend, pb - bend)) < 0.09 * norm(pa - bend) * norm(pb - bend) && dot(pa - bend, pb - bend) > 0)
    return std::nullopt;
  if (budget && !budget->take(strayWidth)) return std::nullopt;
  const size_t before = points.size();
  return separatingOrNone(cutLoopVia(piece, a, b, bend, points, chordSpacing), points, before, children, regions,
                          lineSpacing, strayWidth, norm(pa - bend) + norm(pb - bend), whole);
}

std::vector<Vec2> pointsOf(const IndexLoop& loop, const std::vector<Vec2>& points) {
  std::vector<Vec2> out;
  out.reserve(loop.size());
  for (const int i : loop) out.push_back(points[static_cast<size_t>(i)]);
  return out;
}

ChildRegions::ChildRegions(const std::vector<contour::Region>& r, double lineSpacing) : regions(r) {
  scans.reserve(r.size());
  for (const contour::Region& region : r) scans.emplace_back(region, lineSpacing);
}

std::vector<int> partOfChildren(const std::vector<std::vector<Vec2>>& parts,
                                const std::vector<const contour::ScanLines*>& children, double lineSpacing,
                                std::vector<double>* stray, const std::vector<double>* whole) {
  // overlap[p][c]: part p's overlap with child c.
  std::vector<std::vector<double>> overlap(parts.size(), std::vector<double>(children.size(), 0.0));
  const bool fromWhole = whole && parts.size() == 2 && whole->size() == children.size();
  const size_t small = fromWhole && parts[1].size() < parts[0].size() ? 1 : 0;
  for (size_t p = 0; p < parts.size(); ++p) {
    if (fromWhole && p != small) continue;
    const contour::ScanLines scanned(contour::Region{&parts[p]}, lineSpacing);
    for (size_t c = 0; c < children.size(); ++c) overlap[p][c] = scanned.overlap(*children[c]);
  }
  if (fromWhole)
    for (size_t c = 0; c < children.size(); ++c) overlap[1 - small][c] = std::max(0.0, (*whole)[c] - overlap[small][c]);
  std::vector<int> out(children.size(), -1);
  if (stray) stray->assign(children.size(), 0.0);
  for (size_t c = 0; c < children.size(); ++c) {
    double best = 0, total = 0;
    for (size_t p = 0; p < parts.size(); ++p) {
      const double a = overlap[p][c];
      total += a;
      if (a > best) {
        best = a;
        out[c] = static_cast<int>(p);
      }
    }
    if (stray) (*stray)[c] = total - best;
  }
  return out;
}

std::vector<double> pieceOverlaps(const IndexLoop& piece, const std::vector<Vec2>& points, const std::vector<int>& children,
                                  const ChildRegions& regions, double lineSpacing) {
  const std::vector<Vec2> loop = pointsOf(piece, points);
  const contour::ScanLines scanned(contour::Region{&loop}, lineSpacing);
  std::vector<double> out;
  for (const int c : children) out.push_back(scanned.overlap(regions.scans[static_cast<size_t>(c)]));
  return out;
}

std::vector<double> strayWidths(double lineSpacing) { return {0.0, lineSpacing, 1e300}; }

std::optional<SeparatingCut> trySeparatingCut(const IndexLoop& piece, int a, int b, std::vector<Vec2>& points,
                                              const std::vector<const std::vector<Vec2>*>& obstacles,
                                              const std::vector<int>& children, const ChildRegions& regions,
                                              double chordSpacing, double lineSpacing, double strayWidth,
                                              CutBudget* budget, const std::vector<double>* whole) {
  if (!splittable(piece, a, b)) return std::nullopt;
  const std::vector<Vec2> poly = pointsOf(piece, points);
  if (!chordInside(poly, a, b, obstacles)) return std::nullopt;
  if (strayWidth < 1e299 && crossesChildren(poly[static_cast<size_t>(a)], poly[static_cast<size_t>(b)], children, regions, lineSpacing))
    return std::nullopt;
  if (budget && !budget->take(strayWidth)) return std::nullopt;
  const size_t before = points.size();
  const Vec2 pa = poly[static_cast<size_t>(a)], pb = poly[static_cast<size_t>(b)];
  return separatingOrNone(cutLoop(piece, a, b, points, chordSpacing), points, before, children, regions, lineSpacing,
                          strayWidth, norm(pb - pa), whole);
}

}  // namespace divitor::surface
