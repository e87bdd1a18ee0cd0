#include "core/surface/simple_division.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/contour/medial_axis.h"

namespace divitor::surface {

namespace {

std::pair<Vec2, Vec2> closestPoints(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double best = 1e300;
  std::pair<Vec2, Vec2> out;
  for (const Vec2 p : a)
    for (const Vec2 q : b)
      if (const double d = dot(p - q, p - q); d < best) {
        best = d;
        out = {p, q};
      }
  return out;
}

using Chords = std::vector<std::pair<double, std::pair<int, int>>>;  // (length, (a, b))

Chords chordsWithin(const std::vector<Vec2>& poly, const std::vector<int>& inRoi) {
  Chords chords;
  for (size_t x = 0; x < inRoi.size(); ++x)
    for (size_t y = x + 1; y < inRoi.size(); ++y) {
      const int a = inRoi[x], b = inRoi[y];
      chords.push_back({norm(poly[static_cast<size_t>(a)] - poly[static_cast<size_t>(b)]), {a, b}});
    }
  return chords;
}

// Chords with an end beyond `weighed` (the largest region already searched) that pass
// within `gap` of the children's closest points: where the children nearly touch along
// a long straight gap (a tilted base's top face ending within a slice), the only chord
// between them ends far from the closest points but still runs through them.
Chords chordsThrough(const std::vector<Vec2>& poly, Vec2 mid, double gap, double weighed) {
  Chords chords;
  for (size_t a = 0; a < poly.size(); ++a)
    for (size_t b = a + 1; b < poly.size(); ++b) {
      if (norm(poly[a] - mid) <= weighed && norm(poly[b] - mid) <= weighed) continue;
      if (segmentDistance(mid, poly[a], poly[b]) <= gap)
        chords.push_back({norm(poly[a] - poly[b]), {static_cast<int>(a), static_cast<int>(b)}});
    }
  return chords;
}

// Where the gap between children a and b bends (a strip of base beside the arch whose
// gap to it turns along the arch), a cut bent once inside the gap: bends at the middles
// of the narrowest places of the gap, legs to the piece points nearest each bend that see
// it without crossing a child, the pair that puts the two sides of the gap in different
// parts (a point-in-polygon test before the overlap areas), shortest first.
std::optional<SeparatingCut> bentCut(const IndexLoop& piece, std::vector<Vec2>& points,
                                     const std::vector<const std::vector<Vec2>*>& obstacles, int ca, int cb,
                                     const std::vector<int>& children, const ChildRegions& regions, const DivisionOptions& o,
                                     double strayWidth, CutBudget* budget) {
  constexpr size_t kBends = 32, kLegs = 16;
  const std::vector<Vec2> poly = pointsOf(piece, points);
  const double width = 2 * o.chordSpacing;  // widest gap whose middle is a bend
  struct Bend {
    double width;
    Vec2 at, sideA, sideB;  // the middle, and a point just inside each child
  };
  std::vector<Bend> bends;
  const std::vector<std::vector<Vec2>> pieceLoop{poly};
  for (const auto& [from, to] : {std::pair{ca, cb}, std::pair{cb, ca}}) {
    const auto& near = *regions[static_cast<size_t>(from)][0];
    const std::vector<std::vector<Vec2>> far{*regions[static_cast<size_t>(to)][0]};
    for (const Vec2 v : near) {
      Vec2 w;
      const double d = contour::distanceToLoops(far, v, &w);
      if (d > width || d < 1e-6) continue;
      const Vec2 m = (v + w) * 0.5;
      if (!contour::insideLoop(poly, m) || contour::distanceToLoops(pieceLoop, m) < o.chordSpacing / 2) continue;
      const Vec2 inV = v + (v - m) * 0.5, inW = w + (w - m) * 0.5;
      bends.push_back({d, m, from == ca ? inV : inW, from == ca ? inW : inV});
    }
  }
  std::sort(bends.begin(), bends.end(), [](const Bend& x, const Bend& y) { return x.width < y.width; });
  if (bends.size() > kBends) {  // every stride-th by width, the narrowest first
    std::vector<Bend> kept;
    const double stride = static_cast<double>(bends.size()) / kBends;
    for (size_t k = 0; k < kBends; ++k) kept.push_back(bends[static_cast<size_t>(static_cast<double>(k) * stride)]);
    bends = std::move(kept);
  }
  std::vector<double> whole;
  for (const Bend& bend : bends) {
    std::vector<std::pair<double, int>> legs;
    for (size_t i = 0; i < poly.size(); ++i) legs.push_back({norm(poly[i] - bend.at), static_cast<int>(i)});
    std::sort(legs.begin(), legs.end());
    std::vector<std::pair<double, int>> clear;
    for (const auto& [d, i] : legs) {
      if (clear.size() >= kLegs) break;
      if (legClear(poly, i, bend.at, obstacles, children, regions, o.lineSpacing)) clear.push_back({d, i});
    }
    std::vector<std::pair<double, std::pair<int, int>>> pairs;
    for (size_t x = 0; x < clear.size(); ++x)
      for (size_t y = x + 1; y < clear.size(); ++y) {
        int a = clear[x].second, b = clear[y].second;
        if (a > b) std::swap(a, b);
        // [a..b] closed by the bend: one side of the gap in it, the other not.
        std::vector<Vec2> part(poly.begin() + a, poly.begin() + b + 1);
        part.push_back(bend.at);
        if (contour::insideLoop(part, bend.sideA) == contour::insideLoop(part, bend.sideB)) continue;
        pairs.push_back({clear[x].first + clear[y].first, {a, b}});
      }
    std::sort(pairs.begin(), pairs.end());
    for (const auto& [len, ab] : pairs) {
      if (budget && budget->exhausted(strayWidth)) return std::nullopt;
      if (whole.empty()) whole = pieceOverlaps(piece, points, children, regions, o.lineSpacing);
      if (auto cut = trySeparatingBentCut(piece, ab.first, ab.second, bend.at, points, children, regions,
                                          o.chordSpacing, o.lineSpacing, strayWidth, budget, &whole))
        return cut;
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<SeparatingCut> cutNearClosestPoints(const IndexLoop& piece, std::vector<Vec2>& points,
                                                  const std::vector<const std::vector<Vec2>*>& obstacles, int ca, int cb,
                                                  const std::vector<int>& children, const ChildRegions& regions,
                                                  const DivisionOptions& o, double strayWidth, CutBudget* budget,
                                                  bool throughGap) {
  const auto [qa, qb] = closestPoints(*regions[static_cast<size_t>(ca)][0], *regions[static_cast<size_t>(cb)][0]);
  const Vec2 mid = (qa + qb) * 0.5;
  double radius = std::max(o.roiFactor * norm(qa - qb), 2 * o.chordSpacing);
  const std::vector<Vec2> poly = pointsOf(piece, points);
  std::vector<double> whole;  // the piece's overlaps with the children, once chords are weighed
  // Each separating try costs overlap areas of every child; past the shortest few
  // hundred chords a larger region finds the cut sooner than longer chords in this one
  // (a complex division of a base into 14 crowns otherwise tries every pair, for
  // minutes). The stricter passes reject chords through a child cheaply first
  // (trySeparatingCut), so they look at every chord: the one between the children is
  // often not among the shortest. Stops when the budget is spent.
  auto tryChords = [&](Chords chords, CutBudget* b) -> std::optional<SeparatingCut> {
    constexpr size_t kMaxChordTries = 256;
    if (strayWidth >= 1e299 && chords.size() > kMaxChordTries) {
      std::partial_sort(chords.begin(), chords.begin() + kMaxChordTries, chords.end());
      chords.resize(kMaxChordTries);
    } else {
      std::sort(chords.begin(), chords.end());
    }
    if (!chords.empty() && whole.empty()) whole = pieceOverlaps(piece, points, children, regions, o.lineSpacing);
    for (const auto& [len, ab] : chords) {
      if (b && b->exhausted(strayWidth)) break;
      if (auto cut = trySeparatingCut(piece, ab.first, ab.second, points, obstacles, children, regions, o.chordSpacing,
                                      o.lineSpacing, strayWidth, b, &whole))
        return cut;
    }
    return std::nullopt;
  };
  const double firstRadius = radius;
  double weighed = 0;  // the largest region whose chords were all weighed
  for (int growth = 0; growth <= o.roiGrowthSteps; ++growth, radius *= 2) {
    if (budget && budget->exhausted(strayWidth)) break;
    std::vector<int> inRoi;
    for (size_t i = 0; i < poly.size(); ++i)
      if (norm(poly[i] - mid) <= radius) inRoi.push_back(static_cast<int>(i));
    if (auto cut = tryChords(chordsWithin(poly, inRoi), budget)) return cut;
    if (!budget || !budget->exhausted(strayWidth)) weighed = radius;
  }
  if (CutBudget::strictPass(strayWidth) && (!budget || !budget->exhausted(strayWidth)))
    if (auto cut = bentCut(piece, points, obstacles, ca, cb, children, regions, o, strayWidth, budget)) return cut;
  // Once, in the sliver pass (it takes the clean chords too): each chord through the gap
  // costs O(n) tests, and on a long father thousands pass through it without separating.
  if (!throughGap || !CutBudget::strictPass(strayWidth) || strayWidth <= 0) return std::nullopt;
  // The chords through the gap get a budget of their own: a long father spends the shared
  // one on the growing regions (a 512² arch's front strip under a tilted face).
  CutBudget through{o.strictCutTries, 0};
  return tryChords(chordsThrough(poly, mid, firstRadius, weighed), budget ? &through : nullptr);
}

std::optional<Division> simpleDivision(const std::vector<Vec2>& father, const std::vector<const std::vector<Vec2>*>& obstacles,
                                       const std::vector<contour::Region>& children, const DivisionOptions& o) {
  if (children.size() != 2 || father.size() < 4) return std::nullopt;
  Division d;
  d.points = father;
  IndexLoop whole(father.size());
  std::iota(whole.begin(), whole.end(), 0);
  // A chord between the children first, then any that separates them.
  std::optional<SeparatingCut> cut;
  CutBudget budget{o.strictCutTries, o.lastCutTries};
  const ChildRegions scanned(children, o.lineSpacing);
  for (const double width : strayWidths(o.lineSpacing))
    if (!cut) cut = cutNearClosestPoints(whole, d.points, obstacles, 0, 1, {0, 1}, scanned, o, width, &budget, true);
  if (!cut) return std::nullopt;
  d.parts = {std::move(cut->first), std::move(cut->second)};
  d.childOfPart = {cut->firstChildren[0], cut->secondChildren[0]};
  d.cuts = 1;
  return d;
}

}  // namespace divitor::surface
