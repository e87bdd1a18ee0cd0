#include "core/ortho/cusp_plane.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/geometry/plane_fit.h"
#include "core/ortho/tooth_landmarks.h"

namespace divitor::ortho {

namespace {

constexpr int kMaxPasses = 50;
constexpr double kSettledDeg = 1e-4;
constexpr double kMinSpread = 2.0;  // mm rms across the tips' narrower in-plane direction

std::vector<Vec3> occlusalTips(const std::vector<ToothMesh>& teeth, Vec3 crown) {
  std::vector<const Mesh*> meshes;
  std::vector<int> fdis;
  for (const ToothMesh& t : teeth) meshes.push_back(&t.mesh), fdis.push_back(t.fdi);
  const std::vector<ToothDirections> dirs = refinedArchDirections(meshes, fdis, crown);
  std::vector<Vec3> tips;
  for (size_t i = 0; i < teeth.size(); ++i) tips.push_back(toothLandmarks(fdis[i], *meshes[i], dirs[i]).occlusalTip);
  return tips;
}

}  // namespace

std::optional<CuspPlane> fitCuspPlane(const std::vector<ToothMesh>& teeth, Vec3 start) {
  CuspPlane out;
  Vec3 crown = normalized(start);
  for (int pass = 1; pass <= kMaxPasses; ++pass) {
    const std::vector<Vec3> tips = occlusalTips(teeth, crown);
    const std::optional<FittedPlane> plane = fitPlane(tips, kMinSpread);
    if (!plane) return std::nullopt;
    const Vec3 normal = dot(plane->normal, crown) >= 0 ? plane->normal : -plane->normal;
    const double turnDeg = std::acos(std::clamp(dot(normal, crown), -1.0, 1.0)) * 180 / std::numbers::pi;
    crown = normal;
    out.axis.iterations = pass;
    if (turnDeg < kSettledDeg) break;
  }
  out.axis.crown = crown;
  out.axis.source = "fitted to the cusp tips";
  out.tips = occlusalTips(teeth, crown);
  const std::optional<FittedPlane> plane = fitPlane(out.tips, 0);
  double sq = 0;
  for (const Vec3& p : out.tips) {
    const double r = plane ? dot(p - plane->centroid, crown) : 0;
    sq += r * r;
    out.maxResidual = std::max(out.maxResidual, std::fabs(r));
  }
  out.rmsResidual = std::sqrt(sq / static_cast<double>(out.tips.size()));
  return out;
}

}  // namespace divitor::ortho
