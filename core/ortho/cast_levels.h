#pragma once
// Where a cast's base and crowns are along the slices: the base is a slab of plaster much
// wider than the crowns standing on it, so the slices through it hold the most plaster;
// the crowns lie on the side of the slab that still holds plaster beyond it (the other
// face of the base is flat).
#include <cstddef>
#include <vector>

#include "core/image/volume.h"

namespace divitor::ortho {

struct CastLevels {
  std::vector<size_t> plasterPixels;  // per slice: pixels at or above the plaster threshold
  int crownStep = -1;   // +1: the crowns rise towards increasing k, -1: towards decreasing k
  int baseEdge = 0;     // the base slab's last slice on the crowns' side
  int baseBack = 0;     // its last slice on the other side (a sloping face may lie deep in the slab)
  int crownEnd = 0;     // the last slice beyond the base that holds plaster (the highest tip)
};

struct CastLevelOptions {
  double slabFraction = 0.7;  // slices with at least this share of the fullest slice's plaster are base
};

// @pre volume not empty. plasterHu: material = HU >= plasterHu (an integer).
// @throws BadInput (where) when the volume holds no plaster, or no crowns beyond the base.
CastLevels findCastLevels(const Volume& volume, int plasterHu, const char* where, const CastLevelOptions& options = {});

}  // namespace divitor::ortho
