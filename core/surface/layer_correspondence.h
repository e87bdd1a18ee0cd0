#pragma once
// Correspondence between the contours of two consecutive layers by true overlap of the
// regions they bound (a contour with its direct children, even-odd), never by bounding
// boxes, which overlap almost everywhere on a horseshoe. Outer boundaries correspond to
// outer boundaries, holes to holes. Each connected group of the overlap graph is one
// topological event.
#include <vector>

#include "core/contour/contour.h"

namespace divitor::surface {

enum class EventKind {
  OneToOne,         // 1 → 1
  SimpleDivision,   // 1 → 2
  ComplexDivision,  // 1 → M, M > 2
  SimpleMerge,      // 2 → 1
  ComplexMerge,     // M → 1, M > 2
  ManyToMany,       // M → N, both > 1: not a branching the method resolves
  Birth,            // 0 → 1: a contour starts (capped below)
  Death,            // 1 → 0: a contour ends (capped above)
};

const char* eventName(EventKind kind);

struct LayerEvent {
  EventKind kind = EventKind::OneToOne;
  std::vector<int> lower, upper;  // contour indices in the lower and upper layer
};

struct Overlap {
  int lower = -1, upper = -1;
  double area = 0;
};

// Pairs of same-kind contours (outer/outer, hole/hole) whose regions share area > 0.
// @pre lineSpacing > 0 (the scanline spacing of the overlap integration, mm).
std::vector<Overlap> contourOverlaps(const contour::Layer& lower, const contour::Layer& upper, double lineSpacing);

// Groups overlaps into events; contours in no overlap become births or deaths.
std::vector<LayerEvent> classifyEvents(const contour::Layer& lower, const contour::Layer& upper,
                                       const std::vector<Overlap>& overlaps);

}  // namespace divitor::surface
