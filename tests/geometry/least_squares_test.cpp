#include "core/geometry/least_squares.h"

#include <gtest/gtest.h>

namespace divitor {
namespace {

TEST(LeastSquares, RecoversAParaboloidExactly) {
  // h = 0.3 + 0.1u − 0.2v − 0.5u² + 0.05uv − 0.25v² sampled on a grid.
  LeastSquares<6> fit;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j) {
      const double u = 0.4 * i, v = 0.4 * j;
      fit.add({1, u, v, u * u, u * v, v * v}, 0.3 + 0.1 * u - 0.2 * v - 0.5 * u * u + 0.05 * u * v - 0.25 * v * v);
    }
  const auto x = fit.solve();
  ASSERT_TRUE(x);
  const double expected[6] = {0.3, 0.1, -0.2, -0.5, 0.05, -0.25};
  for (int k = 0; k < 6; ++k) EXPECT_NEAR((*x)[k], expected[k], 1e-9) << k;
}

TEST(LeastSquares, AveragesNoise) {
  LeastSquares<1> fit;
  for (double v : {1.0, 2.0, 3.0, 6.0}) fit.add({1}, v);
  EXPECT_NEAR((*fit.solve())[0], 3.0, 1e-12);
}

TEST(LeastSquares, UndeterminedIsNullopt) {
  // Points on a line do not determine a plane's tilt across it.
  LeastSquares<3> fit;
  for (int i = 0; i < 5; ++i) fit.add({1, double(i), 0}, 2.0 * i);
  EXPECT_FALSE(fit.solve());
  EXPECT_FALSE(LeastSquares<2>{}.solve());
}

}  // namespace
}  // namespace divitor
