#include "core/surface/optimal_tiling.h"

#include <algorithm>
#include <limits>

namespace divitor::surface {

namespace {

double triangleArea(Vec3 a, Vec3 b, Vec3 c) { return 0.5 * norm(cross(b - a, c - a)); }

}  // namespace

BandPath optimalPath(const std::vector<Vec2>& p, double zp, const std::vector<Vec2>& q, double zq,
                     const std::vector<int>& offsetsIn) {
  const int m = static_cast<int>(p.size()), n = static_cast<int>(q.size());
  std::vector<int> offsets = offsetsIn;
  if (offsets.empty())
    for (int j = 0; j < n; ++j) offsets.push_back(j);
  auto P = [&](int i) { const Vec2 v = p[static_cast<size_t>(i % m)]; return Vec3{v.x, v.y, zp}; };
  const double inf = std::numeric_limits<double>::infinity();
  BandPath best;
  double bestCost = inf;
  std::vector<double> cost(static_cast<size_t>((m + 1) * (n + 1)));
  std::vector<char> from(cost.size());
  for (const int j0 : offsets) {
    auto Q = [&](int j) { const Vec2 v = q[static_cast<size_t>((j0 + j) % n)]; return Vec3{v.x, v.y, zq}; };
    auto at = [&](int i, int j) -> size_t { return static_cast<size_t>(i * (n + 1) + j); };
    std::fill(cost.begin(), cost.end(), inf);
    cost[at(0, 0)] = 0;
    for (int i = 0; i <= m; ++i) {
      for (int j = 0; j <= n; ++j) {
        if (i > 0) {
          const double c = cost[at(i - 1, j)] + triangleArea(P(i - 1), P(i), Q(j));
          if (c < cost[at(i, j)]) { cost[at(i, j)] = c; from[at(i, j)] = 'p'; }
        }
        if (j > 0) {
          const double c = cost[at(i, j - 1)] + triangleArea(Q(j), Q(j - 1), P(i));
          if (c < cost[at(i, j)]) { cost[at(i, j)] = c; from[at(i, j)] = 'q'; }
        }
      }
    }
    if (cost[at(m, n)] < bestCost) {
      bestCost = cost[at(m, n)];
      best.startP = 0;
      best.startQ = j0;
      best.steps.clear();
      for (int i = m, j = n; i > 0 || j > 0;) {
        const char s = from[at(i, j)];
        best.steps.push_back(s);
        if (s == 'p') --i;
        else --j;
      }
      std::reverse(best.steps.begin(), best.steps.end());
    }
  }
  return best;
}

}  // namespace divitor::surface
