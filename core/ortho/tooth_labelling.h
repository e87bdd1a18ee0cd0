#pragma once
// Which plaster voxels belong to which tooth, slice by slice from the crown tips down to
// the base, inside the tooth grid's cells (the numbered-grid method, docs/algorithms.md):
//  - a pixel keeps the tooth it had on the slice above when that tooth's cell holds it;
//    the rest of the plaster in the cells is claimed by a breadth-first race from those
//    pixels, brightest first (a watershed: between touching crowns the split follows the
//    darker neck), at most growthLimitMm from them (or growthPerMm times the slice spacing;
//    one pixel once the tooth is below its widest level: its area held still or fell from
//    its peak), so the teeth separated near their tips stay apart where they touch lower down;
//  - plaster that no tooth reaches and that touches neither a tooth nor the cells' edge (a
//    new cusp or tip) goes to the cell whose centre is nearest its centroid;
//  - re-anchoring: when a tooth's plaster runs on over an edge of its cell into unclaimed
//    plaster, that edge moves out by the overflow (at most the tooth's growth limit) and the
//    opposite edge follows by as much but never into the tooth's pixels, and the slice is
//    labelled again: the cell follows a leaning tooth, and grows with a crown that widens
//    beyond it towards the gum (a lower incisor's lingual foot); a key image resets it;
//  - the base face (gingival level): below the crown's widest level,
//    the slice where its area jumps or a share of its outline touches plaster it may not
//    claim; or where the plaster fills the tooth's cell, or plaster no tooth could claim
//    covers a share of it (the base beside the crown);
//    the tooth ends on the slice before it, and before the slices just above it whose
//    area jumped (a sloping face reaching into the cell). Labelling goes on into the base
//    slab until every tooth has met its face (a tilted face lies at different slices).
#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "core/image/volume.h"
#include "core/ortho/cast_levels.h"
#include "core/ortho/tooth_grid.h"

namespace divitor::ortho {

struct LabellingOptions {
  double growthLimitMm = 2.0;  // a tooth grows at most this far from its pixels of the slice above, or
  double growthPerMm = 4.0;    // ... this far per mm between the slices, when farther (a crown's flank
                               // runs out by up to 4 mm per mm near its widest level: thick slices)
  double faceFill = 0.9;       // base face: this share of the cell's pixels is plaster, or
  double faceUnclaimed = 0.15; // ... this share is plaster no tooth could claim (the base beside the crown), or
  double faceContact = 0.2;    // ... this share of the tooth's outline touches such plaster in its cell
  double faceJump = 1.1;       // base face: the area grows by this ratio after it held still, or
  double steadyChange = 0.03;  // ... (held still: changed by at most this share on 2 slices running)
  int maxFaceSlope = 4;        // at most this many sloping slices are taken off above the face
  double metalHu = 2500;       // metal (a needle) and 2 pixels around it are never tooth
};

struct ToothRegion {
  int fdi = 0;
  int firstSlice = -1, lastSlice = -1;   // k range of its voxels (increasing k), -1: none
  int faceSlice = -1;                    // where the base face was found
  int i0 = 0, i1 = 0, j0 = 0, j1 = 0;    // pixel bounds of its voxels (half-open)
  size_t voxels = 0;
  bool reanchored = false;               // its cell followed the plaster on some slice
};

struct ToothLabels {
  int firstSlice = 0, lastSlice = -1;  // slices stored (increasing k)
  int columns = 0, rows = 0;
  std::vector<uint8_t> labels;  // per stored slice, i fastest: 0 none, t + 1 = teeth[t]
  std::vector<ToothRegion> teeth;  // in increasing FDI order, one per tooth of the grid

  uint8_t at(int i, int j, int k) const {
    return labels[(static_cast<size_t>(k - firstSlice) * static_cast<size_t>(rows) + static_cast<size_t>(j)) *
                      static_cast<size_t>(columns) + static_cast<size_t>(i)];
  }
};

// @pre grid from predictGrid over volume.size[2] slices, with at most 254 teeth;
//      keySlices: the slices of the key images (where the cells re-anchor to the grid);
//      plaster = HU >= plasterHu.
ToothLabels labelTeeth(const Volume& volume, int plasterHu, const CastLevels& levels,
                       const std::map<int, std::vector<CellRect>>& grid, const std::set<int>& keySlices,
                       const LabellingOptions& options = {});

}  // namespace divitor::ortho
