#pragma once
// The metal needle reference marks of a plaster box scan. Each cast carries one needle, a
// thin straight cylinder set into its base and rising out of the base face to a tip on
// the occlusal plane; in occlusion the two tips coincide. The lab scans the box upright:
// maxillary cast above (higher patient z, DICOM LPS: +z superior), mandible below, pulled
// apart along the bed axis. So the maxillary needle's tip is its lower end (towards −z),
// the mandible's its upper end (towards +z), and both tips stand in air while the other
// ends are buried in plaster.
//
// A mark's reference point is the centre of the needle's tip face (the phantom's
// "referenceMark.tip"), found to a fraction of a voxel:
//  - metal voxels (HU > metalThreshold) grouped in 3D (26-connected) components;
//  - the needle axis: a least-squares line through the per-slice centroids of the
//    needle's excess HU over its local background (slices where that background is
//    uniform, i.e. the needle is in air or wholly in plaster);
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
  double castThresholdHu = 400;    // plaster vs air, for the cast's extent
  double minNeedleLengthMm = 4;    // shorter metal components are not needles
  double maxNeedleTiltDeg = 20;    // from the slice normal
};

struct NeedleMark {
  batch::Arch role = batch::Arch::Maxillary;  // Maxillary or Mandible: whose cast it is on
  bool manual = false;                        // from the batch file, not detected
  // Tip in voxel index space: sliceIndex is fractional (sub-slice); I_m / I_n is its rounding.
  double column = 0, row = 0, sliceIndex = 0;
  int tipSlice() const;
  Vec3 tip{};     // patient mm
  Vec3 toTip{};   // unit, along the needle towards its tip (patient); zero for a manual mark
  double lengthMm = 0;  // metal length along the axis (0 for manual)
};

// Finds the needle(s) of a series: one for a Maxillary or Mandible series, two for Both.
// `where` names the series in errors (its folder or UID).
// @pre volume.hu.size() == volume.voxelCount().
// @throws BadInput "where: ..." when a needle is missing, there are more metal
//   components than needles expected, a needle is too short, too tilted, or outside the
//   cast's extent, or its tip points the wrong way for the series' role (maxillary tip
//   down, mandible tip up — e.g. the series' roles swapped).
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
