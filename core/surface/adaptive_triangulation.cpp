#include "core/surface/adaptive_triangulation.h"

#include <algorithm>
#include <cmath>

namespace divitor::surface {

namespace {

double dist2(Vec2 a, Vec2 b) { return dot(a - b, a - b); }

// The closest pair (i, j) over both loops: where the walk starts. A strided pass over p
// then a full pass around the best stride point keeps it near O(n·64) on long loops.
std::pair<int, int> closestPair(const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
  const int m = static_cast<int>(p.size());
  const int stride = std::max(1, m / 64);
  double best = 1e300;
  std::pair<int, int> out{0, 0};
  auto scan = [&](int i) {
    const Vec2 pi = p[static_cast<size_t>(i)];
    for (size_t j = 0; j < q.size(); ++j)
      if (const double d = dist2(pi, q[j]); d < best) {
        best = d;
        out = {i, static_cast<int>(j)};
      }
  };
  for (int i = 0; i < m; i += stride) scan(i);
  const int centre = out.first;
  for (int k = -stride; k <= stride; ++k) scan(((centre + k) % m + m) % m);
  return out;
}

// Nearest neighbour of each p (offset from the start), walked forward along q from the
// last neighbour found: advance while a point within a short look-ahead is nearer.
std::vector<int> walkedNeighbours(const std::vector<Vec2>& p, int i0, const std::vector<Vec2>& q, int j0) {
  const int m = static_cast<int>(p.size()), n = static_cast<int>(q.size());
  const int lookAhead = std::max(3, n / 16);
  std::vector<int> nb(static_cast<size_t>(m) + 1, 0);
  int j = 0;
  for (int i = 1; i < m; ++i) {
    const Vec2 pi = p[static_cast<size_t>((i0 + i) % m)];
    auto d = [&](int k) { return dist2(pi, q[static_cast<size_t>((j0 + k) % n)]); };
    // Never run past the last point of q: the remaining p points still need room.
    const int limit = n - 1;
    bool moved = true;
    while (moved) {
      moved = false;
      for (int k = j + 1; k <= std::min(limit, j + lookAhead); ++k)
        if (d(k) < d(j)) {
          j = k;
          moved = true;
          break;
        }
    }
    nb[static_cast<size_t>(i)] = j;
  }
  nb[static_cast<size_t>(m)] = n;  // back to the start, one lap further
  return nb;
}

// Continuity: a run of p points sharing one neighbour and followed by a jump is spread
// over the skipped q points by arc length along p.
void spreadRuns(std::vector<int>& nb, const std::vector<Vec2>& p, int i0) {
  const int m = static_cast<int>(nb.size()) - 1;
  auto pt = [&](int i) { return p[static_cast<size_t>((i0 + i) % m)]; };
  int a = 0;
  while (a < m) {
    int b = a;
    while (b + 1 < m && nb[static_cast<size_t>(b + 1)] == nb[static_cast<size_t>(a)]) ++b;
    const int from = nb[static_cast<size_t>(a)], to = nb[static_cast<size_t>(b + 1)];
    if (b > a && to - from >= 2) {
      std::vector<double> s(static_cast<size_t>(b - a + 2), 0.0);
      for (int i = a; i <= b; ++i) s[static_cast<size_t>(i - a + 1)] = s[static_cast<size_t>(i - a)] + norm(pt(i + 1) - pt(i));
      const double total = s.back();
      for (int i = a + 1; i <= b; ++i) {
        const double f = total > 0 ? s[static_cast<size_t>(i - a)] / total : 0.0;
        nb[static_cast<size_t>(i)] = std::max(nb[static_cast<size_t>(i - 1)], from + static_cast<int>(std::floor(f * (to - from))));
      }
    }
    a = b + 1;
  }
}

}  // namespace

BandPath adaptivePath(const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
  const int m = static_cast<int>(p.size()), n = static_cast<int>(q.size());
  const auto [i0, j0] = closestPair(p, q);
  std::vector<int> nb = walkedNeighbours(p, i0, q, j0);
  spreadRuns(nb, p, i0);
  auto P = [&](int i) { return p[static_cast<size_t>((i0 + i) % m)]; };
  auto Q = [&](int j) { return q[static_cast<size_t>((j0 + j) % n)]; };
  BandPath path{i0, j0, {}};
  path.steps.reserve(static_cast<size_t>(m + n));
  for (int i = 0; i < m; ++i) {
    const int a = nb[static_cast<size_t>(i)], b = nb[static_cast<size_t>(i + 1)];
    if (b == a) {
      path.steps.push_back('p');  // case 1: same neighbour
    } else if (b == a + 1) {
      // case 2: the quad p_i p_i+1 q_a+1 q_a, cut on the shorter diagonal
      if (dist2(P(i), Q(a + 1)) <= dist2(P(i + 1), Q(a))) {
        path.steps.push_back('q');
        path.steps.push_back('p');
      } else {
        path.steps.push_back('p');
        path.steps.push_back('q');
      }
    } else {
      // case 3: skipped points of q go to whichever of p_i, p_i+1 is nearer (a split
      // keeps the path monotone)
      int split = a;
      while (split + 1 < b && dist2(Q(split + 1), P(i)) <= dist2(Q(split + 1), P(i + 1))) ++split;
      for (int k = a; k < split; ++k) path.steps.push_back('q');
      path.steps.push_back('p');
      for (int k = split; k < b; ++k) path.steps.push_back('q');
    }
  }
  return path;
}

std::vector<BandTriangle> tileAdaptive(const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
  return bandTriangles(adaptivePath(p, q), static_cast<int>(p.size()), static_cast<int>(q.size()));
}

}  // namespace divitor::surface
