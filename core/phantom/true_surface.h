#pragma once
// The true surface of a cast, from the analytic shape (not from a voxelisation): the
// boundary of plaster ∪ metal (needle, other metal parts), as points about `step` mm apart with outward normals
// (from plaster or metal into air). A point of one solid's surface is kept when it is
// not strictly inside another solid of the cast. Bubbles' inner surfaces are EXCLUDED
// (trapped air must get no surface); they are listed in ground-truth.json instead.
#include <filesystem>
#include <vector>

#include "core/phantom/plaster_cast.h"
#include "core/phantom/rigid_transform.h"
#include "core/phantom/solid_primitives.h"

namespace divitor::phantom {

// In the cast's occlusal frame. Pre: step > 0.
std::vector<SurfacePoint> sampleTrueSurface(const CastModel& cast, double step);

std::vector<SurfacePoint> transformed(const std::vector<SurfacePoint>& points, const RigidTransform& t);

// Binary little-endian PLY: vertex x y z nx ny nz (float). Via a temporary file + rename.
void writeSurfacePly(const std::filesystem::path& path, const std::vector<SurfacePoint>& points);
// Reads back what writeSurfacePly wrote (BadInput naming the file otherwise).
std::vector<SurfacePoint> readSurfacePly(const std::filesystem::path& path);

}  // namespace divitor::phantom
