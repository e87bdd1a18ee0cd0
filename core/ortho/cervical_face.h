#pragma once
// Where the gum line cuts a crown: the base's face around the tooth. Under the tooth there
// is no surface at all (the crown continues into the base), so the grey values under its
// footprint cannot place the cut; the base beside it can. With a box-shaped partial-volume
// model a voxel of the base's face slice holds the base's share s of its cube; the crown,
// cut there, holds the other 1 − s of it. Measured from the unlabelled pixels in a ring
// around the tooth (the base on its buccal and lingual sides), so on a tilted cast it is
// the face's height at the tooth, not at a slice.
#include "core/image/volume.h"
#include "core/ortho/tooth_labelling.h"

namespace divitor::ortho {

struct CervicalFace {
  double air = 0, plaster = 0;  // grey levels: beside the tooth's tip, and 2·iso − air
  // The grey value a crown voxel of slice k keeps once cut at the face: plaster scaled to
  // the crown's share of the voxel.
  double crownLevel(const Volume& volume, const ToothLabels& labels, const ToothRegion& tooth, int k, int labelK) const;
};

// @pre tooth has voxels; tipSlice holds labels (its ring is air, far from the base).
CervicalFace cervicalFace(const Volume& volume, const ToothLabels& labels, const ToothRegion& tooth, int tipSlice,
                          double iso);

}  // namespace divitor::ortho
