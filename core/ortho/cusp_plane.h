#pragma once
// The occlusal plane through the cusps (README "Measurements", Frame): the plane fitted
// through one tip per tooth (ToothLandmarks::occlusalTip: incisal points and canine tips,
// premolars' buccal cusps, molars' mesiobuccal cusps), the tips re-taken in the frame of
// the new plane until it settles. What orthodontists measure parallel to; the gum line
// (fitOcclusalAxis) can lean several degrees from it on a real arch.
#include <optional>
#include <vector>

#include "core/ortho/occlusal_frame.h"
#include "core/ortho/tooth_mesh.h"

namespace divitor::ortho {

struct CuspPlane {
  OcclusalAxis axis;         // source "fitted to the cusp tips"
  double rmsResidual = 0;    // mm, of the tips from the plane
  double maxResidual = 0;
  std::vector<Vec3> tips;    // the tips it runs through, in the order of the teeth
};

// From `start` (the crown side of the axis, e.g. the gum-line fit), least squares
// (orthogonal distances) through the teeth's occlusal tips in the arch frame of the current
// axis (refinedArchDirections), refitted until it turns by less than 1e-4 degree (at most
// 50 passes). nullopt when the tips do not span a plane (fewer than 3, or less than 2 mm rms
// across their narrower direction: a sextant alone). Pre: teeth non-empty, each mesh with
// triangles; start unit.
std::optional<CuspPlane> fitCuspPlane(const std::vector<ToothMesh>& teeth, Vec3 start);

}  // namespace divitor::ortho
