#pragma once
// Where a flat face of the contour-stack surface really lies between two slices. A cap
// on the last layer of material, or a step ring (a tooth standing on the base), sits on
// a slice or at mid-height, while the iso-surface crosses somewhere between the slices:
// up to half a slice of error over the largest faces of a cast (the base's top and its
// face around the teeth). The grey values say where: with a box-shaped partial-volume
// model each voxel holds the material fraction f = (v − air)/(material − air) of its
// cube, so a face with material on the `from` side, between slice k (material) and
// k + d (air), lies at z_k + d·dz·(f_k + f_{k+d} − 1/2) (exact for a flat face within
// half a slice on either side of the midpoint; a consistent estimate otherwise).
// The same per column gives the face's summit: a cusp's tip is a dome whose apex lies
// up to a slice above the last layer, which a flat cap at the mean height cuts off.
#include <functional>
#include <optional>

#include "core/contour/contour.h"
#include "core/contour/polygon_overlap.h"
#include "core/image/volume.h"

namespace divitor::surface {

// How far beyond the layer at `z` (mm, container frame) the face closing the region lies,
// towards `direction` (+1: towards the next layer up, −1: down).
constexpr double kSummitRise = 0.1;  // slices; the noise of one column's offset is ~0.02

struct FaceEstimate {
  double offset = 0;  // mm, the mean over the closing columns; 0 when unknown
  // The closing column reaching furthest (x, y in the container frame) and its offset,
  // when it rises clearly (kSummitRise) beyond the mean: a dome, not a plateau.
  std::optional<Vec2> summit;
  double summitOffset = 0;
};
using FaceOffset = std::function<FaceEstimate(const contour::Region& region, double z, int direction)>;

struct GreyLevels {
  double air = -1000, material = 1000, iso = 0;
};

// The offset averaged over the pixel columns inside `region` (even-odd) whose sample on
// the layer is material (> iso) and whose sample one slice towards `direction` is not
// (outside the volume counts as air): the columns the face actually closes; the summit
// is the one of them with the largest offset, if kSummitRise beyond the mean. Offsets clamped to [0.05, 0.95] slice so a
// face never meets a layer. Offset 0 and no summit when no column qualifies.
// @pre volume spacing > 0, levels.air < levels.iso < levels.material; region loops in the
//      container frame (x = i·spacing.x, y = j·spacing.y, z = k·spacing.z).
FaceEstimate faceEstimate(const Volume& volume, const GreyLevels& levels, const contour::Region& region, double z,
                          int direction);

}  // namespace divitor::surface
