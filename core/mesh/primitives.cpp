#include "core/mesh/primitives.h"

#include <cmath>
#include <numbers>

#include "core/error/error.h"

namespace divitor {

Mesh makeBox(Vec3 lo, Vec3 hi) {
  Mesh m;
  for (int k = 0; k < 8; ++k) m.vertices.push_back({k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z});
  // Two triangles per face, counter-clockwise seen from outside.
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

Mesh makeUvSphere(Vec3 c, double radius, int rings, int segments) {
  if (rings < 2 || segments < 3) throwUsage("makeUvSphere: needs rings >= 2 and segments >= 3");
  Mesh m;
  const auto seg = static_cast<uint32_t>(segments);
  m.vertices.push_back(c + Vec3{0, 0, radius});
  for (int i = 1; i < rings; ++i) {
    const double theta = std::numbers::pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * std::numbers::pi * j / segments;
      m.vertices.push_back(c + Vec3{radius * std::sin(theta) * std::cos(phi), radius * std::sin(theta) * std::sin(phi),
                                    radius * std::cos(theta)});
    }
  }
  m.vertices.push_back(c + Vec3{0, 0, -radius});
  const auto south = static_cast<uint32_t>(m.vertices.size() - 1);
  auto ring = [&](int i, uint32_t j) { return 1 + static_cast<uint32_t>(i - 1) * seg + j % seg; };
  for (uint32_t j = 0; j < seg; ++j) m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i)
    for (uint32_t j = 0; j < seg; ++j) {
      m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  for (uint32_t j = 0; j < seg; ++j) m.triangles.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
  return m;
}

Mesh makeTorus(Vec3 c, double R, double r, int majorSegments, int minorSegments) {
  if (majorSegments < 3 || minorSegments < 3 || !(R > r) || !(r > 0)) throwUsage("makeTorus: needs R > r > 0 and >= 3 segments");
  Mesh m;
  const auto nu = static_cast<uint32_t>(majorSegments), nv = static_cast<uint32_t>(minorSegments);
  for (uint32_t i = 0; i < nu; ++i) {
    const double u = 2 * std::numbers::pi * i / nu;
    for (uint32_t j = 0; j < nv; ++j) {
      const double v = 2 * std::numbers::pi * j / nv;
      m.vertices.push_back(c + Vec3{(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
    }
  }
  auto at = [&](uint32_t i, uint32_t j) { return (i % nu) * nv + j % nv; };
  for (uint32_t i = 0; i < nu; ++i)
    for (uint32_t j = 0; j < nv; ++j) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

}  // namespace divitor
