#include "core/ortho/quadrant_numbering.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/error/error.h"

namespace divitor::ortho {

namespace {

// Mean mesiodistal crown widths (mm) of permanent teeth, central incisor to third molar,
// rounded from the usual tooth-size tables (e.g. Moyers' and Bolton's samples).
constexpr double kUpper[8] = {8.6, 6.7, 7.8, 7.0, 6.7, 10.2, 9.3, 8.6};
constexpr double kLower[8] = {5.4, 5.9, 6.9, 7.0, 7.1, 11.1, 10.5, 10.2};
constexpr double kUpperVl[8] = {7.0, 6.2, 8.1, 9.2, 9.3, 11.3, 11.1, 10.5};
constexpr double kLowerVl[8] = {5.9, 6.2, 7.6, 7.8, 8.2, 10.5, 10.2, 9.8};

enum class Kind { Start, Neck, End };

struct Boundary {
  double at = 0;
  Kind kind = Kind::Start;
  double ratio = 0;  // necks
  size_t run = 0;
};

}  // namespace

double typicalMesiodistalMm(batch::Arch jaw, int position) {
  if (position < 1 || position > 8) throw Error(ErrorKind::Internal, "quadrant numbering", "position out of 1..8");
  return (jaw == batch::Arch::Mandible ? kLower : kUpper)[position - 1];
}

double typicalVestibulolingualMm(batch::Arch jaw, int position) {
  if (position < 1 || position > 8) throw Error(ErrorKind::Internal, "quadrant numbering", "position out of 1..8");
  return (jaw == batch::Arch::Mandible ? kLowerVl : kUpperVl)[position - 1];
}

QuadrantNumbering numberQuadrant(const std::vector<ProfileRun>& runs, batch::Arch jaw, const QuadrantNumberingOptions& o) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (runs.empty()) return {{}, 0};
  std::vector<Boundary> b;
  for (size_t r = 0; r < runs.size(); ++r) {
    b.push_back({runs[r].nearMm, Kind::Start, 0, r});
    for (const ProfileNeck& n : runs[r].necks) b.push_back({n.atMm, Kind::Neck, n.ratio, r});
    b.push_back({runs[r].farMm, Kind::End, 0, r});
  }
  const size_t m = b.size();
  auto sq = [](double v) { return v * v; };
  auto md = [&](int p) { return o.sizeScale * typicalMesiodistalMm(jaw, p); };
  auto vl = [&](int p) { return o.sizeScale * typicalVestibulolingualMm(jaw, p); };
  auto spaceCost = [&](double gap, int a, int p) {
    double expected = 0;
    for (int q = a + 1; q < p; ++q) expected += md(q);
    return sq((std::max(0.0, gap) - expected) / (o.spaceSigmaMm + o.spaceSigmaShare * expected)) + o.skipCost * (p - a - 1);
  };
  auto cutCost = [&](double r) { return sq(r / o.cutSigma); };
  auto keepCost = [&](double r) { return sq((1 - r) / o.keepSigma); };
  // best[j][p]: everything up to boundary j covered, the last tooth ending at j in position p.
  std::vector<std::array<double, 9>> best(m);
  std::vector<std::array<std::pair<size_t, int>, 9>> from(m);  // (start boundary, previous position)
  for (auto& row : best) row.fill(kInf);
  // The end boundary of the run before run r (or none).
  auto previousEnd = [&](size_t r) {
    for (size_t i = 0; i < m; ++i)
      if (b[i].kind == Kind::End && b[i].run + 1 == r) return i;
    return m;
  };
  for (size_t j = 0; j < m; ++j) {
    if (b[j].kind == Kind::Start) continue;
    for (size_t i = j; i-- > 0;) {
      if (b[i].run != b[j].run) break;
      if (b[i].kind == Kind::End) break;
      // Tooth from boundary i to j: every neck strictly between is kept.
      double inside = 0;
      for (size_t q = i + 1; q < j; ++q) inside += keepCost(b[q].ratio);
      const double cut = b[j].kind == Kind::Neck ? cutCost(b[j].ratio) : 0;
      const double length = b[j].at - b[i].at;
      const ProfileRun& run = runs[b[j].run];
      double across = 0;
      for (const auto& [at, width] : run.across)
        if (at >= b[i].at && at < b[j].at) across = std::max(across, width);
      for (int p = 1; p <= 8; ++p) {
        const double wider = run.across.empty() ? 0.0 : std::max(0.0, across - vl(p));
        const double own = inside + cut + sq((length - md(p)) / o.widthSigmaMm) +
                           sq(wider / o.acrossSigmaMm) + (p == 8 ? o.thirdMolarCost : 0.0);
        if (b[i].kind == Kind::Neck) {
          for (int a = 1; a < p; ++a)
            if (best[i][a] < kInf) {
              const double c = best[i][a] + spaceCost(0, a, p) + own;
              if (c < best[j][p]) best[j][p] = c, from[j][p] = {i, a};
            }
        } else {  // a run's start: after the gap from the run before, or from the midline
          const size_t e = previousEnd(b[i].run);
          if (e == m) {
            const double c = spaceCost(b[i].at, 0, p) + own;
            if (c < best[j][p]) best[j][p] = c, from[j][p] = {i, 0};
          } else {
            for (int a = 1; a < p; ++a)
              if (best[e][a] < kInf) {
                const double c = best[e][a] + spaceCost(b[i].at - b[e].at, a, p) + own;
                if (c < best[j][p]) best[j][p] = c, from[j][p] = {i, a};
              }
          }
        }
      }
    }
  }
  size_t j = m - 1;
  int p = 0;
  for (int q = 1; q <= 8; ++q)
    if (best[j][q] < kInf && (p == 0 || best[j][q] < best[j][p])) p = q;
  if (p == 0) return {{}, kInf};
  const double total = best[j][p];
  std::vector<QuadrantTooth> teeth;
  while (p > 0) {
    const auto [i, a] = from[j][p];
    teeth.push_back({b[i].at, b[j].at, p});
    if (a == 0) break;
    j = b[i].kind == Kind::Neck ? i : previousEnd(b[i].run);
    p = a;
  }
  std::reverse(teeth.begin(), teeth.end());
  return {teeth, total};
}

}  // namespace divitor::ortho
