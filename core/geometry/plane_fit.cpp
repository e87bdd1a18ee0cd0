#include "core/geometry/plane_fit.h"

#include <algorithm>
#include <cmath>

namespace divitor {

SymmetricEigen symmetricEigen(std::array<std::array<double, 3>, 3> a) {
  std::array<std::array<double, 3>, 3> v{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    if (off < 1e-30) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (std::fabs(a[p][q]) < 1e-300) continue;
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < 3; ++k) {  // A ← A·J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // A ← Jᵀ·A
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int i, int j) { return a[i][i] < a[j][j]; });
  SymmetricEigen out;
  for (int n = 0; n < 3; ++n) {
    const int c = order[static_cast<size_t>(n)];
    out.values[static_cast<size_t>(n)] = a[c][c];
    out.vectors[static_cast<size_t>(n)] = {v[0][c], v[1][c], v[2][c]};
  }
  return out;
}

std::optional<FittedPlane> fitPlane(const std::vector<Vec3>& points, double minExtent) {
  if (points.size() < 3) return std::nullopt;
  Vec3 c{};
  for (const Vec3& p : points) c += p;
  c = c / static_cast<double>(points.size());
  std::array<std::array<double, 3>, 3> cov{};
  for (const Vec3& p : points) {
    const Vec3 d = p - c;
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 3; ++s) cov[static_cast<size_t>(r)][static_cast<size_t>(s)] += d[r] * d[s];
  }
  for (auto& row : cov)
    for (double& x : row) x /= static_cast<double>(points.size());
  const SymmetricEigen e = symmetricEigen(cov);
  FittedPlane plane;
  plane.centroid = c;
  plane.normal = normalized(e.vectors[0]);
  plane.rms = std::sqrt(std::max(0.0, e.values[0]));
  plane.extent = std::sqrt(std::max(0.0, e.values[1]));
  if (plane.extent < minExtent) return std::nullopt;
  return plane;
}

}  // namespace divitor
