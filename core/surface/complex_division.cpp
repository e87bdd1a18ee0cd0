#include "core/surface/complex_division.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/contour/medial_axis.h"

namespace divitor::surface {

namespace {

struct Piece {
  IndexLoop loop;
  std::vector<int> children;
};

// Medial points that are local minima of the inscribed radius (necks), narrowest first.
std::vector<contour::MedialPoint> necks(const contour::MedialAxis& axis) {
  std::vector<char> minimum(axis.points.size(), 1);
  for (const auto& [a, b] : axis.edges) {
    const double ra = axis.points[static_cast<size_t>(a)].radius, rb = axis.points[static_cast<size_t>(b)].radius;
    if (ra > rb) minimum[static_cast<size_t>(a)] = 0;
    if (rb > ra) minimum[static_cast<size_t>(b)] = 0;
  }
  std::vector<contour::MedialPoint> out;
  for (size_t i = 0; i < axis.points.size(); ++i)
    if (minimum[i]) out.push_back(axis.points[i]);
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.radius < y.radius; });
  return out;
}

// The chord of an inscribed circle: the piece's point nearest the centre, and the nearest
// one on the opposite side of the centre.
std::pair<int, int> circleChord(const std::vector<Vec2>& poly, Vec2 centre) {
  int a = -1, b = -1;
  double da = 1e300, db = 1e300;
  for (size_t i = 0; i < poly.size(); ++i)
    if (const double d = norm(poly[i] - centre); d < da) {
      da = d;
      a = static_cast<int>(i);
    }
  const Vec2 toA = poly[static_cast<size_t>(a)] - centre;
  for (size_t i = 0; i < poly.size(); ++i) {
    if (dot(poly[i] - centre, toA) >= 0) continue;
    if (const double d = norm(poly[i] - centre); d < db) {
      db = d;
      b = static_cast<int>(i);
    }
  }
  return {a, b};
}

std::optional<SeparatingCut> cutAtNarrowest(const Piece& piece, std::vector<Vec2>& points,
                                            const std::vector<const std::vector<Vec2>*>& obstacles,
                                            const ChildRegions& children, const DivisionOptions& o,
                                            CutBudget& budget) {
  const std::vector<Vec2> poly = pointsOf(piece.loop, points);
  std::vector<std::vector<Vec2>> loops{poly};
  std::vector<const std::vector<Vec2>*> inside;
  for (const auto* ob : obstacles)
    if (contour::insideLoop(poly, ob->front())) {
      loops.push_back(*ob);
      inside.push_back(ob);
    }
  const double spacing = std::max(o.chordSpacing / 2, 1e-3);
  const contour::MedialAxis axis = contour::medialAxis(loops, spacing);
  const std::vector<contour::MedialPoint> candidates = necks(axis);
  const size_t tries = std::min<size_t>(candidates.size(), 200);
  const std::vector<double> whole = pieceOverlaps(piece.loop, points, piece.children, children, o.lineSpacing);
  // Strict first (the chord passes between the children), then any separating chord.
  for (const double width : strayWidths(o.lineSpacing)) {
    for (size_t c = 0; c < tries && !budget.exhausted(width); ++c) {
      const auto [a, b] = circleChord(poly, candidates[c].centre);
      if (a < 0 || b < 0) continue;
      if (auto cut = trySeparatingCut(piece.loop, a, b, points, inside, piece.children, children, o.chordSpacing, o.lineSpacing,
                                      width, &budget, &whole))
        return cut;
    }
    // No neck separates them: the simple-division search between each pair of children.
    for (size_t x = 0; x < piece.children.size(); ++x)
      for (size_t y = x + 1; y < piece.children.size() && !budget.exhausted(width); ++y)
        if (auto cut = cutNearClosestPoints(piece.loop, points, inside, piece.children[x], piece.children[y], piece.children,
                                            children, o, width, &budget))
          return cut;
  }
  return std::nullopt;
}

}  // namespace

std::optional<Division> complexDivision(const std::vector<Vec2>& father, const std::vector<const std::vector<Vec2>*>& obstacles,
                                        const std::vector<contour::Region>& children, const DivisionOptions& o) {
  if (children.size() < 2 || father.size() < 4) return std::nullopt;
  Division d;
  d.points = father;
  CutBudget budget{o.strictCutTries, o.lastCutTries};  // shared by all the division's cuts
  const ChildRegions scanned(children, o.lineSpacing);
  std::vector<Piece> open(1);
  open[0].loop.resize(father.size());
  std::iota(open[0].loop.begin(), open[0].loop.end(), 0);
  open[0].children.resize(children.size());
  std::iota(open[0].children.begin(), open[0].children.end(), 0);
  while (!open.empty()) {
    Piece piece = std::move(open.back());
    open.pop_back();
    if (piece.children.size() == 1) {
      d.parts.push_back(std::move(piece.loop));
      d.childOfPart.push_back(piece.children[0]);
      continue;
    }
    auto cut = cutAtNarrowest(piece, d.points, obstacles, scanned, o, budget);
    if (!cut) return std::nullopt;
    ++d.cuts;
    open.push_back({std::move(cut->first), std::move(cut->firstChildren)});
    open.push_back({std::move(cut->second), std::move(cut->secondChildren)});
  }
  return d;
}

}  // namespace divitor::surface
