#pragma once
// Where a labelled tooth meets a neighbour, the plane between them at sub-voxel precision.
// The label boundary lies wherever the two floods met (tooth_labelling.h), up to a voxel or
// more off the contact and in voxel steps. The plane contains the crown axis, faces between
// the line between the two crowns and the label boundary's plane, and lies where their
// union is narrowest (orientation and place): for convex crowns, at the contact. The
// tooth's volume for its own mesh (tooth_segmentation.cpp) is then cut by these planes
// through a grey-value ramp, which the iso-contours interpolate exactly.
#include <cstddef>
#include <vector>

#include "core/geometry/vec.h"
#include "core/image/volume.h"
#include "core/ortho/tooth_labelling.h"

namespace divitor::ortho {

// Positions in the volume's grid frame in mm: (i·spacing.x, j·spacing.y, k·spacing.z).
struct ToothSeparation {
  size_t neighbour = 0;  // index in labels.teeth
  Vec3 point;            // on the plane: the centroid of the shared faces
  Vec3 normal;           // unit, pointing into the tooth
  double reach = 0;      // the plane applies within this distance of `point`
};

inline Vec3 gridMm(const Volume& volume, double i, double j, double k) {
  return {i * volume.spacing.x, j * volume.spacing.y, k * volume.spacing.z};
}

// Grey levels of air and plaster: a voxel's share of material is (v - air) / (material - air).
struct CrownGrey {
  double air = -1000, material = 1000;
};

// For every tooth (indexed as labels.teeth), one plane per neighbour that shares at least a
// few voxel faces spread over more than a line with it (a contact of a voxel or two is left
// to the labels). Each contact is computed once: both teeth get the same plane, normals
// opposite. crownAxis (unit, grid frame, either sign): the direction the crowns stand in;
// the planes contain it.
std::vector<std::vector<ToothSeparation>> toothSeparations(const ToothLabels& labels, const Volume& volume,
                                                           const CrownGrey& grey, Vec3 crownAxis);

}  // namespace divitor::ortho
