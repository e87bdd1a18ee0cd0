#include "core/geometry/plane_fit.h"

#include <gtest/gtest.h>

#include <random>

namespace divitor {
namespace {

TEST(SymmetricEigen, SortsEigenvaluesAndGivesTheirVectors) {
  // diag(1, 4, 9) rotated by 30° about z.
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  const std::array<std::array<double, 3>, 3> a{{{c * c * 1 + s * s * 4, c * s * (4 - 1), 0}, {c * s * (4 - 1), s * s * 1 + c * c * 4, 0}, {0, 0, 9}}};
  const SymmetricEigen e = symmetricEigen(a);
  EXPECT_NEAR(e.values[0], 1, 1e-12);
  EXPECT_NEAR(e.values[1], 4, 1e-12);
  EXPECT_NEAR(e.values[2], 9, 1e-12);
  EXPECT_NEAR(std::fabs(dot(e.vectors[0], Vec3{c, -s, 0})), 1, 1e-12);
  EXPECT_NEAR(std::fabs(e.vectors[2].z), 1, 1e-12);
}

TEST(FitPlane, RecoversANoisyTiltedPlane) {
  const Vec3 n = normalized(Vec3{0.2, -0.3, 1});
  const Vec3 u = normalized(cross(n, Vec3{1, 0, 0})), w = cross(n, u);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> along(-5, 5);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<Vec3> points;
  for (int k = 0; k < 400; ++k) points.push_back(Vec3{1, 2, 3} + u * along(rng) + w * along(rng) + n * noise(rng));
  const auto plane = fitPlane(points, 0.5);
  ASSERT_TRUE(plane);
  EXPECT_GT(std::fabs(dot(plane->normal, n)), 0.9999);
  EXPECT_NEAR(dot(plane->centroid - Vec3{1, 2, 3}, n), 0, 0.005);
  EXPECT_NEAR(plane->rms, 0.01, 0.003);
  EXPECT_GT(plane->extent, 2.0);
}

TEST(FitPlane, DefinesNoPlaneForTooFewOrCollinearPoints) {
  EXPECT_FALSE(fitPlane({{0, 0, 0}, {1, 1, 1}}, 0.1));
  EXPECT_FALSE(fitPlane({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3.0000001}}, 0.1));
}

}  // namespace
}  // namespace divitor
