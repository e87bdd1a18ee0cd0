#include "core/ortho/tooth_separation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/geometry/plane_fit.h"

namespace divitor::ortho {

namespace {

// Fewer shared faces than this, or spread over less than a voxel: no plane.
constexpr size_t kMinSharedFaces = 6;
constexpr double kNeckSearch = 0.6;  // mm either way along the normal
constexpr double kNeckStep = 0.02;   // mm
constexpr double kNeckRadius = 2.5;  // mm of the plane sampled around the shared faces' centroid
constexpr double kNeckTurnStep = 2 * 3.14159265358979323846 / 180;  // rad, at most, between the orientations tried

// Trilinear grey value at grid position p (mm); the caller keeps p inside the volume.
double greyAt(const Volume& volume, Vec3 p) {
  const double x = p.x / volume.spacing.x, y = p.y / volume.spacing.y, z = p.z / volume.spacing.z;
  const int i = std::clamp(static_cast<int>(std::floor(x)), 0, volume.size[0] - 2);
  const int j = std::clamp(static_cast<int>(std::floor(y)), 0, volume.size[1] - 2);
  const int k = std::clamp(static_cast<int>(std::floor(z)), 0, std::max(0, volume.size[2] - 2));
  const double fx = std::clamp(x - i, 0.0, 1.0), fy = std::clamp(y - j, 0.0, 1.0);
  const double fz = volume.size[2] > 1 ? std::clamp(z - k, 0.0, 1.0) : 0.0;
  double out = 0;
  for (int dz = 0; dz < (volume.size[2] > 1 ? 2 : 1); ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        out += (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz) * volume.at(i + dx, j + dy, k + dz);
  return out;
}

// How much of the two crowns a plane cuts: over a grid of samples within kNeckRadius of
// `centre`, the share of material (box partial-volume model, grey values interpolated)
// where the nearest voxel is labelled a or b or is air; in the base or another tooth nothing.
double crossSection(const Volume& volume, const ToothLabels& labels, uint8_t a, uint8_t b, Vec3 centre, Vec3 normal,
                    const CrownGrey& grey) {
  const Vec3 u = normalized(std::fabs(normal.z) < 0.9 ? cross(normal, Vec3{0, 0, 1}) : cross(normal, Vec3{1, 0, 0}));
  const Vec3 v = cross(normal, u);
  const double step = 0.5 * std::min(volume.spacing.x, volume.spacing.y);
  const int n = static_cast<int>(kNeckRadius / step);
  double sum = 0;
  for (int si = -n; si <= n; ++si)
    for (int ti = -n; ti <= n; ++ti) {
      if (si * si + ti * ti > n * n) continue;
      const Vec3 p = centre + u * (si * step) + v * (ti * step);
      const int i = static_cast<int>(std::lround(p.x / volume.spacing.x));
      const int j = static_cast<int>(std::lround(p.y / volume.spacing.y));
      const int k = static_cast<int>(std::lround(p.z / volume.spacing.z));
      if (i < 0 || j < 0 || i >= labels.columns || j >= labels.rows || k < labels.firstSlice || k > labels.lastSlice) continue;
      const uint8_t l = labels.at(i, j, k);
      const double share = std::clamp((greyAt(volume, p) - grey.air) / (grey.material - grey.air), 0.0, 1.0);
      // The crowns' own voxels and the partial-volume air around them (no jump where a
      // sample crosses into an unlabelled edge voxel); not the base or another tooth.
      if (l == a || l == b || (l == 0 && share < 0.5)) sum += share;
    }
  return sum;
}

struct Neck {
  double offset = 0, area = std::numeric_limits<double>::infinity();
};

// Where two convex crowns touch their union is narrowest: the offset along `normal`,
// within kNeckSearch of `point`, of the least cross-section (ties: the nearest to point).
Neck neckOffset(const Volume& volume, const ToothLabels& labels, uint8_t a, uint8_t b, Vec3 point, Vec3 normal,
                const CrownGrey& grey) {
  const int steps = static_cast<int>(std::lround(kNeckSearch / kNeckStep));
  Neck best;
  for (int n = 0; n <= 2 * steps; ++n) {
    const int signedStep = (n % 2 ? 1 : -1) * ((n + 1) / 2);  // 0, +1, -1, +2, -2, ...
    const double t = signedStep * kNeckStep;
    const double area = crossSection(volume, labels, a, b, point + normal * t, normal, grey);
    if (area < best.area) best = {t, area};
  }
  return best;
}

// v turned by `angle` about the unit axis (Rodrigues).
Vec3 turned(Vec3 v, Vec3 axis, double angle) {
  return v * std::cos(angle) + cross(axis, v) * std::sin(angle) + axis * (dot(axis, v) * (1 - std::cos(angle)));
}

}  // namespace

std::vector<std::vector<ToothSeparation>> toothSeparations(const ToothLabels& labels, const Volume& volume,
                                                           const CrownGrey& grey, Vec3 crownAxis) {
  const size_t teeth = labels.teeth.size();
  std::vector<Vec3> centroids(teeth);
  // (lower label, higher label) → centres of the voxel faces they share, each seen once
  // from the lower label's side.
  std::map<std::pair<uint8_t, uint8_t>, std::vector<Vec3>> shared;
  for (size_t t = 0; t < teeth; ++t) {
    const ToothRegion& r = labels.teeth[t];
    const uint8_t own = static_cast<uint8_t>(t + 1);
    Vec3 sum{};
    size_t count = 0;
    if (r.firstSlice < 0) continue;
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
            if (other <= own) continue;  // air, itself, or a pair the lower label already saw
            shared[{own, other}].push_back(gridMm(volume, (i + q[0]) / 2.0, (j + q[1]) / 2.0, (k + q[2]) / 2.0));
          }
        }
    if (count > 0) centroids[t] = sum / static_cast<double>(count);
  }
  const double voxel = std::max({volume.spacing.x, volume.spacing.y, volume.spacing.z});
  std::vector<std::vector<ToothSeparation>> out(teeth);
  for (const auto& [pair, faces] : shared) {
    if (faces.size() < kMinSharedFaces) continue;
    const auto plane = fitPlane(faces, voxel);
    if (!plane) continue;
    const auto [a, b] = pair;
    const size_t ta = a - 1u, tb = b - 1u;
    // Square to the line between the two crowns, across the crown axis (the centroids of
    // a molar and a premolar lie at different heights): a plane fitted to the label
    // boundary's staircase is a few degrees off, and a cut tilted by θ leaves a rim
    // r·sin θ beyond the contact on both crowns (0.1-0.2 mm over a 2 mm cut face), which
    // their widths pick up.
    Vec3 across = centroids[ta] - centroids[tb];
    across -= crownAxis * dot(across, crownAxis);
    const Vec3 intoA = norm(across) > 0 ? normalized(across)
                                        : (dot(plane->normal, centroids[ta] - plane->centroid) >= 0 ? plane->normal
                                                                                                     : -plane->normal);
    double far = 0;
    for (const Vec3& f : faces) far = std::max(far, norm(f - plane->centroid));
    ToothSeparation s;
    // The contact of two crowns of different shapes (a premolar against a molar) need not
    // face along the line between them; the label boundary's plane says which way it
    // turns, but only to within its staircase. The plane takes the orientation between the
    // two (turned about the crown axis) where the union's section is least (the neck), ties
    // to the least turn.
    const Vec3 axis = normalized(crownAxis);
    Vec3 staircase = plane->normal - axis * dot(plane->normal, axis);
    if (dot(staircase, intoA) < 0) staircase = -staircase;
    const double turn = norm(staircase) > 0 ? std::atan2(dot(cross(intoA, normalized(staircase)), axis), dot(intoA, normalized(staircase))) : 0;
    const int turns = static_cast<int>(std::ceil(std::fabs(turn) / kNeckTurnStep));
    Neck best = neckOffset(volume, labels, a, b, plane->centroid, intoA, grey);
    Vec3 normal = intoA;
    for (int n = 1; n <= turns; ++n) {
      const Vec3 turnedNormal = normalized(turned(intoA, axis, turn * n / turns));
      const Neck neck = neckOffset(volume, labels, a, b, plane->centroid, turnedNormal, grey);
      if (neck.area < best.area) best = neck, normal = turnedNormal;
    }
    s.point = plane->centroid + normal * best.offset;
    s.reach = far + 2 * voxel;
    s.neighbour = tb;
    s.normal = normal;
    out[ta].push_back(s);
    s.neighbour = ta;
    s.normal = -normal;
    out[tb].push_back(s);
  }
  return out;
}

}  // namespace divitor::ortho
