#pragma once
// Cutting a contour along a chord between two of its points: the operation both branching
// cases (simple and complex division) are made of. The chord is subdivided and shared by
// the two parts, in opposite directions, so the surface built on them stays closed.
#include <optional>
#include <vector>

#include "core/contour/contour.h"
#include "core/contour/polygon_overlap.h"

namespace divitor::surface {

// A contour made of indices into a shared point array.
using IndexLoop = std::vector<int>;

// True when the segment between loop points i and j lies inside the loop: it crosses no
// edge of the loop (other than at its ends) nor of any obstacle loop, its midpoint is
// inside, and it leaves each end at least 5° off the loop's edges there (a needle in a
// part folds its band). @pre i != j, loop closed with at least 4 points.
bool chordInside(const std::vector<Vec2>& loop, int i, int j, const std::vector<const std::vector<Vec2>*>& obstacles);

// Splits `loop` (indices into `points`) at its positions a and b (cyclic distance >= 2)
// into [a..b] + chord(b→a) and [b..a] + chord(a→b); chord points at about `spacing` are
// appended to `points`. Both parts keep the loop's orientation.
std::pair<IndexLoop, IndexLoop> cutLoop(const IndexLoop& loop, int a, int b, std::vector<Vec2>& points, double spacing);

std::vector<Vec2> pointsOf(const IndexLoop& loop, const std::vector<Vec2>& points);

// As cutLoop, the cut running from a through the interior point `bend` to b (a bent cut).
std::pair<IndexLoop, IndexLoop> cutLoopVia(const IndexLoop& loop, int a, int b, Vec2 bend, std::vector<Vec2>& points,
                                           double spacing);

// A division's children: regions (an outer loop with its holes, even-odd) and their scan
// lines, computed once for the thousands of cuts one division weighs against them.
struct ChildRegions {
  ChildRegions(const std::vector<contour::Region>& regions, double lineSpacing);
  std::vector<contour::Region> regions;
  std::vector<contour::ScanLines> scans;
  size_t size() const { return regions.size(); }
  const contour::Region& operator[](size_t i) const { return regions[i]; }
};

// For each child the part it overlaps most (-1 if none). `stray` (optional) receives, per
// child, its area in the other parts. `whole` (optional, two parts only): each child's
// overlap with the loop the parts were cut from; the larger part's is then that less the
// smaller's (the parts share the chord, so on every scan line their intervals partition
// the loop's), and only the smaller part is scanned. @pre children scanned at lineSpacing.
std::vector<int> partOfChildren(const std::vector<std::vector<Vec2>>& parts,
                                const std::vector<const contour::ScanLines*>& children, double lineSpacing,
                                std::vector<double>* stray = nullptr, const std::vector<double>* whole = nullptr);

// Each of `children`'s overlap with the loop `piece` (indices into points): partOfChildren's
// `whole`, computed once for all the cuts weighed on one piece.
std::vector<double> pieceOverlaps(const IndexLoop& piece, const std::vector<Vec2>& points, const std::vector<int>& children,
                                  const ChildRegions& regions, double lineSpacing);

// A cut of `piece` at its positions a, b that leaves at least one of `children` on each
// side (children given by index into `regions`); nullopt (and `points` unchanged) when
// the chord leaves the piece, crosses an obstacle, does not separate the children, or
// leaves more than chord length × `strayWidth` of some child's area in the other part: a
// chord through a child instead of between children leaves a piece of it in the other
// part, whose band then leans across the whole gap to a child it does not hold, and
// even a sliver makes the bands of the two children cross above the chord.
struct SeparatingCut {
  IndexLoop first, second;
  std::vector<int> firstChildren, secondChildren;
};

// How many chords one division may still weigh by overlap areas (the costly part of
// trySeparatingCut, milliseconds with a dozen children), in the strict passes and in the
// last one. A father with many crowns and noisy edges otherwise weighs every chord of every
// region of interest of every pair of children: one 512² phantom arch took more than 30
// minutes. Past the strict budget only the last pass (any separating chord, among the
// shortest) is tried; past both the division fails, and the slab takes the fallback.
struct CutBudget {
  size_t strictLeft = 0, lastLeft = 0;
  static bool strictPass(double strayWidth) { return strayWidth < 1e299; }
  bool exhausted(double strayWidth) const { return (strictPass(strayWidth) ? strictLeft : lastLeft) == 0; }
  bool take(double strayWidth) {
    size_t& left = strictPass(strayWidth) ? strictLeft : lastLeft;
    if (left == 0) return false;
    --left;
    return true;
  }
};

// budget: counted and obeyed; none: no limit. whole: pieceOverlaps of piece and children.
std::optional<SeparatingCut> trySeparatingCut(const IndexLoop& piece, int a, int b, std::vector<Vec2>& points,
                                              const std::vector<const std::vector<Vec2>*>& obstacles,
                                              const std::vector<int>& children, const ChildRegions& regions,
                                              double chordSpacing, double lineSpacing, double strayWidth = 1e300,
                                              CutBudget* budget = nullptr, const std::vector<double>* whole = nullptr);

// The stray widths tried in turn: a chord clear of every child, one that cuts at most a
// scanline-wide sliver off a child, any separating chord.
std::vector<double> strayWidths(double lineSpacing);

// A bent cut a → bend → b of `piece` (bend strictly inside it): where the gap between two
// children bends, no straight chord separates them without cutting a child. The two legs
// (checked by legClear) must stay inside the piece, cross no obstacle and no child's
// boundary (but near their ends on the piece); the cut must leave no more than the cut's
// length × strayWidth of a child on the wrong side; otherwise as trySeparatingCut.
std::optional<SeparatingCut> trySeparatingBentCut(const IndexLoop& piece, int a, int b, Vec2 bend, std::vector<Vec2>& points,
                                                  const std::vector<int>& children, const ChildRegions& regions,
                                                  double chordSpacing, double lineSpacing, double strayWidth,
                                                  CutBudget* budget, const std::vector<double>* whole);

// Whether the leg from piece point i to the interior point `bend` may be part of a bent
// cut: inside the piece and off its edges at i, across no obstacle nor child boundary
// (but within 2·margin of the piece).
bool legClear(const std::vector<Vec2>& poly, int i, Vec2 bend, const std::vector<const std::vector<Vec2>*>& obstacles,
              const std::vector<int>& children, const ChildRegions& regions, double margin);

// The result of a division: the father split into one part per child.
struct Division {
  std::vector<Vec2> points;        // the father's points, then the new chord points
  std::vector<IndexLoop> parts;    // index loops into points
  std::vector<int> childOfPart;    // which child each part is tiled to
  int cuts = 0;
};

}  // namespace divitor::surface
