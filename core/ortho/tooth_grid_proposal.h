#pragma once
// An automatic first proposal of the tooth grid from the arch's shape, so that the common
// case needs no hand work. On a slice through the crowns, they stand side by side along
// the arch:
//  1. the plaster there (metal and its rim, and specks, left out) is fitted by a parabola,
//     the arch's medial curve, b = p0 + p1·a + p2·a² with (a, b) the image axes in the
//     order that fits better (the arch opening along rows or along columns);
//  2. each pixel is projected on the curve; the plaster per arc-length bin is the arch's
//     thickness profile along the curve: its runs (between gaps) and their local minima
//     thinner than neckCandidateRatio of the peaks beside them (candidate necks);
//  3. the midline is the gap or neck near the curve's vertex that lets both quadrants be
//     cut and numbered at least cost (step 4); the quadrant of each side
//     from the patient frame: the anterior direction points from the arch's ends to its
//     vertex, superior is against the crowns on a maxillary cast and with them on a
//     mandible, left = posterior × superior (DICOM LPS: x = y × z);
//  4. which necks separate teeth and which FDI position each tooth holds are chosen
//     together by size, space and neck depth (quadrant_numbering.h): crowded teeth with a
//     shallow neck are still two, and a missing tooth's place is not given to its neighbour;
//  5. each tooth's cell is the bounding box of its pixels plus a margin.
// Every slice from the base to the highest tip is tried (crowns may stand on an alveolar
// ridge of any height, or a tilted base face); among the slices that stand two or more
// teeth apart and whose pieces fit teeth (mean numbering cost) within maxCostRatio of the
// best slice's — a ridge or the base joining the crowns fits ten times worse — the one kept
// scores best: each of its teeth adds the number of slices with
// the same tooth (FDI number) at the same place along the arch (within matchMm), less
// minSupport of all slices, so a slice that has every tooth wins, and a false neck, a
// split cusp or a number that few slices give cost the slice that has them; of the runs of
// slices scoring within nearBestShare of the best, the middle of the one nearest the base
// is kept (the crowns' fullest sections, clear of a tilted base face).
#include "core/batch/render_batch.h"
#include "core/image/volume.h"
#include "core/ortho/cast_levels.h"

namespace divitor::ortho {

struct GridProposalOptions {
  double metalHu = 2500;         // metal (a needle) and 2 pixels around it are not tooth
  double minPieceAreaMm2 = 3;    // smaller plaster pieces are specks or the needle's rim
  double binMm = 0.25;           // arc-length bin of the thickness profile
  double neckCandidateRatio = 0.95; // a local minimum thinner than this share of the peaks beside it may be a neck
  double maxToothShare = 1.7;    // a piece longer than this share of its position's typical width is not one tooth
  double maxCostRatio = 4;       // a slice whose teeth fit this much worse on average than the best slice's is no crown level
  double maxAcrossMm = 16;       // plaster wider across the arch than this is the base, not crowns (the widest molars are ~12 mm)
  double midlineSearchMm = 4.5;  // the midline is a gap or neck this close to the arch curve's vertex
  double midlineSigmaMm = 1.5;   // ... costing ((its distance from the vertex) / this)²
  double neckWindowMm = 4;       // ... within this distance along the curve
  double minToothLengthMm = 2.5; // shorter pieces along the curve are not teeth
  double minToothAreaMm2 = 5;
  double cellMarginMm = 1.0;     // around each tooth's pixels
  double matchMm = 1.2;          // two slices' teeth are the same when their FDI numbers agree and centres are this close along the arch
  double minSupport = 0.3;       // a tooth found on fewer than this share of the slices costs its slice
  double nearBestShare = 0.1;    // slices scoring within this share of the best count as best
  // One dentition's teeth are large or small together: the typical widths are scaled by a
  // factor common to both quadrants, costing ((scale - 1) / this)² (the spread of a
  // person's mean tooth size, about 5 % of the mean), tried within ±sizeScaleRange of 1.
  double sizeScaleSigma = 0.05;
  double sizeScaleRange = 0.15;
};

// @pre jaw Maxillary or Mandible; levels from findCastLevels with the same plasterHu.
// @throws BadInput "<tooth-grid><key-image role=R slice=S> (proposed): ..." when no slice
//   holds an arch to fit, or more than 8 teeth are found on one side of the midline.
batch::KeyImage proposeToothGrid(const Volume& volume, batch::Arch jaw, int plasterHu, const CastLevels& levels,
                                 const GridProposalOptions& options = {});

}  // namespace divitor::ortho
