#pragma once
// Where the gum line cuts a crown: the base's face around the tooth. Under the tooth there
// is no surface at all (the crown continues into the base), so the grey values under its
// footprint cannot place the cut; the base beside it can. With a box-shaped partial-volume
// model a voxel of the base's face slice holds the base's share s of its cube; the crown,
// cut there, holds the other 1 − s of it. Measured in a ring of unlabelled pixels around
// the tooth (the base on its buccal and lingual sides): each pixel's column says where the
// face crosses it, and a plane through those heights, read at the tooth's centre, is the
// face's height at the tooth, also where the face slopes (a tilted cast); its slope gives
// the face's height under every pixel of the tooth.
#include "core/image/volume.h"
#include "core/ortho/tooth_labelling.h"

namespace divitor::ortho {

struct CervicalFace {
  double air = 0, plaster = 0;  // grey levels: beside the tooth's tip, and 2·iso − air
  double gumSlice = 0;          // the face's height at the tooth's centre, as a fractional slice index
  double centreI = 0, centreJ = 0;  // the tooth's centre (pixels)
  double slopeI = 0, slopeJ = 0;    // the face's slope: slices per pixel along i and j (0: level or unknown)
  int crownStep = 1;            // +1: the crown rises towards increasing k
  // The face's height at pixel (i, j), as a fractional slice index.
  double gumSliceAt(int i, int j) const { return gumSlice + slopeI * (i - centreI) + slopeJ * (j - centreJ); }
  // The base's share of voxel (i, j, k) under the face: at the tooth's centre without i, j.
  double baseShare(int k) const;
  double baseShare(int i, int j, int k) const;
  // The grey value a crown voxel of slice k keeps once cut at the face: plaster scaled to
  // the crown's share of the voxel.
  double crownLevel(int k) const { return air + (1 - baseShare(k)) * (plaster - air); }
};

// @pre tooth has voxels; its tip slice (the last towards crownStep) holds labels, and its
// ring there is air, far from the base.
CervicalFace cervicalFace(const Volume& volume, const ToothLabels& labels, const ToothRegion& tooth, int crownStep,
                          double iso);

}  // namespace divitor::ortho
