#pragma once
// Simple division (1 → 2): the closest points q_a, q_b of the two children, a region of
// interest of radius k·dist(q_a, q_b) around their midpoint, and the father cut between
// its nearest points inside that region — the shortest chord there that stays inside the
// father and leaves one child on each side. The region grows when no chord qualifies.
#include <optional>
#include <vector>

#include "core/contour/polygon_overlap.h"
#include "core/surface/loop_cut.h"

namespace divitor::surface {

struct DivisionOptions {
  double roiFactor = 1.75;   // k, in 1.5–2 per the method
  int roiGrowthSteps = 3;    // times the region doubles before giving up
  double chordSpacing = 1;   // mm between the points added on a cut chord
  double lineSpacing = 0.1;  // mm, scanline spacing of overlap areas
  size_t strictCutTries = 4000;  // per division, chords weighed in the strict passes (CutBudget)
  size_t lastCutTries = 1000;   // ... and in the last pass
};

// @pre father closed, at least 6 points, oriented like the children; children[0..1]
//      regions (outer loop first) that overlap the father; obstacles: loops nested in the
//      father that a chord must not cross.
// @return the father split in two parts, part k tiled to childOfPart[k]; nullopt when no
//      separating chord exists.
std::optional<Division> simpleDivision(const std::vector<Vec2>& father, const std::vector<const std::vector<Vec2>*>& obstacles,
                                       const std::vector<contour::Region>& children, const DivisionOptions& options);

// The search of simpleDivision on a piece of a father with several children: the region
// of interest between children `a` and `b` (indices into regions), and the shortest chord
// in it that leaves at least one of the piece's `children` on each side and no more than
// chord length × strayWidth of any child on the wrong side. throughGap: the sliver pass
// (0 < strayWidth < ∞) then also weighs the chords of the whole piece that run through the
// first region (a long chord along a straight gap between the children), O(n²) distance tests.
std::optional<SeparatingCut> cutNearClosestPoints(const IndexLoop& piece, std::vector<Vec2>& points,
                                                  const std::vector<const std::vector<Vec2>*>& obstacles, int a, int b,
                                                  const std::vector<int>& children, const ChildRegions& regions,
                                                  const DivisionOptions& options, double strayWidth,
                                                  CutBudget* budget = nullptr, bool throughGap = false);

}  // namespace divitor::surface
