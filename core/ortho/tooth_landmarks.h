#pragma once
// The landmarks of one segmented crown, found on its mesh in the tooth's own directions
// (occlusal_frame.h): contact points, the extremes across the arch, the cervical level,
// the highest point and the cusp tips the arch measurements need.
#include <optional>

#include "core/mesh/mesh.h"
#include "core/ortho/occlusal_frame.h"

namespace divitor::ortho {

struct ToothLandmarks {
  int fdi = 0;
  ToothDirections directions;
  // Each extreme point: the centre of the crown's surface within 0.15 mm (0.25 mm for the
  // highest point) of the crown's extreme plane in that direction, set onto the plane.
  // Along the distal direction: the mesial and distal contact points.
  Vec3 mesialContact, distalContact;
  // Along the buccal direction (in the occlusal plane).
  Vec3 buccalPoint, lingualPoint;
  // Along the crown direction: lowest (where the crown leaves the cast: the cervical cut)
  // and highest (incisal edge, cusp tip).
  Vec3 cervicalPoint, highestPoint;
  // Footprint centre: midway between the extremes along distal and buccal, at half crown height.
  Vec3 centre;
  // The summit of the cusp the arch measurements use: the canine's cusp tip (the crown's
  // summit), a first or second molar's mesiobuccal cusp tip (the summit of its mesial-buccal
  // quarter). Absent for other teeth or when no surface lies there.
  std::optional<Vec3> cuspTip;
  // The tip the occlusal plane runs through (README "Measurements", Frame): incisors and
  // canines the crown's summit, premolars the buccal cusp tip (the summit of the buccal
  // half), molars the mesiobuccal cusp tip (of the mesial-buccal quarter); the highest
  // point when no surface lies in that part.
  Vec3 occlusalTip;
  // The distances between the extreme planes (the mesh's extent) along distal, buccal, crown.
  double mesiodistalWidth = 0, vestibulolingualWidth = 0, crownHeight = 0;  // mm
};

// Pre: the mesh has vertices and triangles; directions unit and perpendicular.
ToothLandmarks toothLandmarks(int fdi, const Mesh& mesh, const ToothDirections& directions);

// ToothLandmarks::centre alone (cheap: the arch curve's refits use it).
Vec3 footprintCentre(const Mesh& mesh, const ToothDirections& directions);

}  // namespace divitor::ortho
