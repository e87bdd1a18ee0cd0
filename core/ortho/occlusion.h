#pragma once
// Occlusion correction from the two needle marks: sets the scanned mandible in occlusion
// with the scanned maxillary and removes the bed slope, without scanning the casts again.
//
// Conventions (patient frame, DICOM LPS mm, +z superior; the box lies on the bed either
// way round, maxillary cast above or below the mandible, pulled apart along the box's
// axis; the series' roles, not the z order, say which cast is which):
//   V_err = tip_maxillary − tip_mandible = (e_x, e_y, dist_Z): from the mandible's tip up to
//     the maxillary's. dist_Z = (I_m − I_n)·RZ when both slice indices count from one
//     slice lattice along +z; computed from the tips' patient z, so two series with
//     different first slices still agree. (e_x, e_y) is the tips' in-plane deviation: the
//     bed slope tilts the box's axis away from the slice normal.
//   R has rows X, Y, Z: Z = V̂_err; Y = normalised(Y_w − (Y_w·Z)Z), Y_w = (0,1,0) (X_w =
//     (1,0,0) and Y = Z × X when V̂_err is within 25° of Y_w); X = Y × Z. So R·V̂_err =
//     (0,0,1): R turns the box's axis onto patient +z (the bed-slope correction), det R = +1.
//   T_maxil = [R | 0], T_mand = [R | (0, 0, ‖V_err‖)]: after them the tips coincide.
//   The common frame (the "occlusion frame"): the scanned maxillary's patient frame
//     rotated by R about the patient origin — i.e. with the bed slope removed.
// The box turned: with the maxillary below, V_err points along −z and R is a ≈180° turn
// about patient y (Y stays patient y): it sets the maxillary above, as a box turned the
// other way round on the bed (about the vertical) is undone. V_err must lie within
// maxTiltDeg of the bed axis either way; the bed slope (tiltX/Y) is that of the box's own
// axis, maxillary side up.
#include <string>

#include "core/geometry/vec.h"
#include "core/mesh/mesh.h"
#include "core/mesh/rigid_transform.h"
#include "core/ortho/reference_marks.h"

namespace divitor::ortho {

// Rows X, Y, Z as above from any non-zero direction. @throws BadInput (where) for a zero vector.
Mat3 occlusionRotation(Vec3 errorVector, const std::string& where = "occlusion");

struct OcclusionCorrection {
  Vec3 maxillaryTip{}, mandibleTip{};  // patient mm
  double maxillaryTipSlice = 0, mandibleTipSlice = 0;  // I_m, I_n (fractional, each in its own series)
  double distZ = 0;                    // mm
  Vec3 errorVector{};                  // V_err
  Mat3 rotation;                       // R
  Transform maxillary, mandible;       // T_maxil, T_mand
  double slopeDeg = 0;                 // angle of R (the bed slope removed)
  // The bed slope as Ry(tiltY)·Rx(tiltX) turning +z onto V̂_err (the phantom's --tilt-x/-y):
  // tiltX = asin(−V̂.y), tiltY = atan2(V̂.x, V̂.z).
  double tiltXDeg = 0, tiltYDeg = 0;
  bool boxTurned = false;              // the maxillary lay below the mandible (V_err along −z)
};

struct OcclusionOptions {
  double maxTiltDeg = 20;     // V_err further from +z than this: swapped or upside-down marks
  double minDistanceMm = 1;   // tips closer than this: the casts were not pulled apart (or one mark twice)
};

// @throws BadInput (where) when a mark has the wrong role, the tips are closer than
//   minDistanceMm, or V_err leans more than maxTiltDeg from the bed axis.
OcclusionCorrection computeOcclusion(const NeedleMark& maxillary, const NeedleMark& mandible,
                                     const std::string& where = "occlusion", const OcclusionOptions& options = {});

// Both arches moved into the occlusion frame and merged into one mesh (maxillary first;
// labels kept only when both carry them).
Mesh occludedModel(const Mesh& maxillary, const Mesh& mandible, const OcclusionCorrection& correction);

// Angle in degrees of a rotation matrix (0..180).
double rotationAngleDeg(const Mat3& r);

}  // namespace divitor::ortho
