#pragma once
// An automatic first proposal of the tooth grid from the arch's shape, so that the common
// case needs no hand work. On a slice through the crowns just above the base, they stand
// side by side along the arch with their full footprints:
//  1. the plaster there (metal and its rim, and specks, left out) is fitted by a parabola,
//     the arch's medial curve, b = p0 + p1·a + p2·a² with (a, b) the image axes in the
//     order that fits better (the arch opening along rows or along columns);
//  2. each pixel is projected on the curve; the plaster per arc-length bin is the arch's
//     thickness profile along the curve, whose deep minima (necks, or gaps) separate teeth;
//  3. the teeth are numbered from the midline (the neck nearest the curve's vertex)
//     outwards, the quadrant from the side of the midline in the patient frame: the
//     anterior direction points from the arch's ends to its vertex, superior is against
//     the crowns on a maxillary cast and with them on a mandible, left = posterior ×
//     superior (DICOM LPS: x = y × z);
//  4. each tooth's cell is the bounding box of its pixels plus a margin.
// Every slice up to searchMm beyond the base is tried (a tilted base face meets the crowns
// at different slices); the number of teeth found on most slices wins, and the middle of
// the longest run of slices with that number is kept.
#include "core/batch/render_batch.h"
#include "core/image/volume.h"
#include "core/ortho/cast_levels.h"

namespace divitor::ortho {

struct GridProposalOptions {
  double metalHu = 2500;         // metal (a needle) and 2 pixels around it are not tooth
  double minPieceAreaMm2 = 3;    // smaller plaster pieces are specks or the needle's rim
  double binMm = 0.25;           // arc-length bin of the thickness profile
  double neckRatio = 0.5;        // a neck is thinner than this share of the thickness either side
  double neckWindowMm = 4;       // ... within this distance along the curve
  double minToothLengthMm = 2.5; // shorter pieces along the curve are not teeth
  double minToothAreaMm2 = 5;
  double cellMarginMm = 1.0;     // around each tooth's pixels
  double searchMm = 4;           // slices tried: this far beyond the base slab
};

// @pre jaw Maxillary or Mandible; levels from findCastLevels with the same plasterHu.
// @throws BadInput "<tooth-grid><key-image role=R slice=S> (proposed): ..." when no slice
//   holds an arch to fit, or more than 8 teeth are found on one side of the midline.
batch::KeyImage proposeToothGrid(const Volume& volume, batch::Arch jaw, int plasterHu, const CastLevels& levels,
                                 const GridProposalOptions& options = {});

}  // namespace divitor::ortho
