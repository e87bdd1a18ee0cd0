#include "core/ortho/tooth_separation.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/geometry/plane_fit.h"

namespace divitor::ortho {

namespace {

// Fewer shared faces than this, or spread over less than a voxel: no plane.
constexpr size_t kMinSharedFaces = 6;

}  // namespace

std::vector<ToothSeparation> toothSeparations(const ToothLabels& labels, const Volume& volume, size_t tooth) {
  const ToothRegion& r = labels.teeth[tooth];
  const uint8_t own = static_cast<uint8_t>(tooth + 1);
  std::map<uint8_t, std::vector<Vec3>> shared;  // neighbour label → face centres
  Vec3 sum{};
  size_t count = 0;
  if (r.firstSlice < 0) return {};
  for (int k = r.firstSlice; k <= r.lastSlice; ++k)
    for (int j = r.j0; j < r.j1; ++j)
      for (int i = r.i0; i < r.i1; ++i) {
        if (labels.at(i, j, k) != own) continue;
        sum += gridMm(volume, i, j, k);
        ++count;
        const int n[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k}, {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
        for (const auto& q : n) {
          if (q[0] < 0 || q[0] >= labels.columns || q[1] < 0 || q[1] >= labels.rows || q[2] < labels.firstSlice ||
              q[2] > labels.lastSlice)
            continue;
          const uint8_t other = labels.at(q[0], q[1], q[2]);
          if (other == 0 || other == own) continue;
          shared[other].push_back(gridMm(volume, (i + q[0]) / 2.0, (j + q[1]) / 2.0, (k + q[2]) / 2.0));
        }
      }
  if (count == 0) return {};
  const Vec3 centroid = sum / static_cast<double>(count);
  const double voxel = std::max({volume.spacing.x, volume.spacing.y, volume.spacing.z});
  std::vector<ToothSeparation> out;
  for (const auto& [label, faces] : shared) {
    if (faces.size() < kMinSharedFaces) continue;
    const auto plane = fitPlane(faces, voxel);
    if (!plane) continue;
    ToothSeparation s;
    s.neighbour = static_cast<size_t>(label - 1);
    s.point = plane->centroid;
    s.normal = dot(plane->normal, centroid - plane->centroid) >= 0 ? plane->normal : -plane->normal;
    double far = 0;
    for (const Vec3& f : faces) far = std::max(far, norm(f - plane->centroid));
    s.reach = far + 2 * voxel;
    out.push_back(s);
  }
  return out;
}

}  // namespace divitor::ortho
