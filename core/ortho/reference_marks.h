#pragma once
// The metal needle reference marks of a plaster box scan. Each cast has one needle, a
// thin straight cylinder whose tip lies on the occlusal plane; in occlusion the two tips
// coincide. The box holds a needle either set into the cast's base (rising out of the base
// face) or itself, beside the cast (both ends in air), and may lean it; the box lies in the
// scanner either way round (maxillary above or below along the bed axis). So the series'
// role says which cast a needle belongs to, and the tip is the needle's end towards that
// cast's crowns (the side of the base slab that holds the crowns, cast_levels.h), not the
// end in air nor a patient direction. The tip must stand in air.
//
// A mark's reference point is the centre of the needle's tip face (the phantom's
// "referenceMark.tip"), found to a fraction of a voxel:
//  - metal standing in air: a seed is a voxel above metalThreshold less than a quarter of
//    whose ring 1.5-2.5 mm around it in its slice is plaster (between the cast and metal
//    thresholds); a component grows from its seeds (26-connected) through the voxels above
//    metalEdgeHu standing in air. Metal streaks make both errors of a plain threshold: bright
//    lines over plaster pass it (sheets through the needle across the base and the crowns)
//    and a dark line between two metal parts cuts the needle below it; a streak line covers
//    less of a ring than a quarter, plaster behind it more. Pieces of one needle (split where
//    it passes a crown) one after the other along one axis, with metal between them, are
//    joined;
//  - a needle is a component at least minNeedleLengthMm long along its principal axis,
//    minNeedleAspect times longer than it is wide, within maxNeedleTiltDeg of the slice
//    normal and within maxDistanceFromCastMm of the cast (the box's other metal fails one of
//    these); needle-like metal that gives no mark (its end towards the crowns in plaster,
//    too short in air) is dropped before two are called ambiguous;
//  - the needle axis: a line fitted (outliers beyond three robust deviations left out)
//    through the sections' centres in the slices standing in clear air (the slice and its
//    neighbours in air, the ring's median at the needle's air level): a slice that the base
//    face crosses in part of its thickness has a background sloping across the section,
//    which moves its centroid. A section's centre is the centroid of its excess HU over the
//    ring's mean in a disc re-centred on it until it settles: the needle's own streak lines
//    run through its centre, so the field is point-symmetric there;
//  - the tip along the slices: the end-region metal volume (sum of excess HU beyond a
//    reference slice, divided by one full slice's excess) — the volume of a cylinder
//    between a plane and its end face is the full-slice area times the axial distance
//    to the face centre, whatever the tilt — so partial-volume end slices count in.
#include <optional>
#include <string>
#include <vector>

#include "core/batch/arch.h"
#include "core/batch/render_batch.h"
#include "core/geometry/vec.h"
#include "core/image/volume.h"

namespace divitor::ortho {

struct MarkDetectionOptions {
  double metalThresholdHu = 2500;  // well above plaster (~1800), below metal (~3000)
  double metalEdgeHu = 1000;       // half-way from air to metal: a needle's edge, above a streak line over air
  double castThresholdHu = 400;    // plaster vs air, for the cast's extent
  double minNeedleLengthMm = 4;    // shorter metal components are not needles
  double minNeedleAspect = 4;      // length over width: a needle, not a screw or a plate
  double maxNeedleTiltDeg = 20;    // from the slice normal
  double maxDistanceFromCastMm = 20;  // a needle held by the box stands beside the cast
};

struct NeedleMark {
  batch::Arch role = batch::Arch::Maxillary;  // Maxillary or Mandible: whose cast it is on
  bool manual = false;                        // from the batch file, not detected
  // Tip in voxel index space: sliceIndex is fractional (sub-slice); I_m / I_n is its rounding.
  double column = 0, row = 0, sliceIndex = 0;
  int tipSlice() const;
  Vec3 tip{};     // patient mm
  Vec3 toTip{};   // unit, along the needle towards its tip (patient); zero for a manual mark
  bool tipTowardsSuperior = false;  // detected: the tip points to +z (a mandible in an upright box)
  double lengthMm = 0;  // metal length along the axis (0 for manual)
};

// Finds the needle(s) of a series: one for a Maxillary or Mandible series, two for Both.
// `where` names the series in errors (its folder or UID).
// @pre volume.hu.size() == volume.voxelCount().
// The series' role is the marks' role; a Both series' two marks are told apart by height
// (maxillary above: one series cannot tell a box turned over).
// @throws BadInput "where: ..." naming every metal component when no needle-like one is
//   found or more than expected are (give the mark by hand), or the tip end stands in
//   plaster or is too short in air to measure.
std::vector<NeedleMark> detectReferenceMarks(const Volume& volume, batch::Arch seriesRole, const std::string& where,
                                             const MarkDetectionOptions& options = {});

// A mark given by hand (batch file <mark role slice column row>): the tip voxel position.
// @throws BadInput when it lies outside the volume, or there is no metal within 1 mm of it.
NeedleMark manualReferenceMark(const Volume& volume, const batch::ReferenceMark& mark, const std::string& where,
                               const MarkDetectionOptions& options = {});

// The marks of one series: manual ones for `seriesRole` replace detection; otherwise
// detected (when marks.detect). Returns one mark per cast the series shows.
// @throws BadInput when a cast's mark is missing (detection off, none given) or a role is
//   given twice.
std::vector<NeedleMark> seriesReferenceMarks(const Volume& volume, batch::Arch seriesRole,
                                             const batch::ReferenceMarks& marks, const std::string& where,
                                             const MarkDetectionOptions& options = {});

}  // namespace divitor::ortho
