#include "core/ortho/tooth_grid_proposal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/error/error.h"
#include "core/ortho/tooth_grid.h"

namespace divitor::ortho {

namespace {

struct Pixel {
  int i, j;
};

// The slice's plaster pieces of at least minPieceAreaMm2, without metal and its rim.
std::vector<Pixel> archPixels(const Volume& volume, int k, int plasterHu, const GridProposalOptions& o) {
  const int columns = volume.size[0], rows = volume.size[1];
  const int16_t* s = volume.slice(k);
  auto at = [columns](int i, int j) { return static_cast<size_t>(j) * static_cast<size_t>(columns) + static_cast<size_t>(i); };
  std::vector<uint8_t> mask(volume.sliceVoxels(), 0);
  for (size_t p = 0; p < mask.size(); ++p) mask[p] = s[p] >= plasterHu ? 1 : 0;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < columns; ++i) {
      if (s[at(i, j)] < o.metalHu) continue;
      for (int dj = -2; dj <= 2; ++dj)
        for (int di = -2; di <= 2; ++di)
          if (i + di >= 0 && j + dj >= 0 && i + di < columns && j + dj < rows) mask[at(i + di, j + dj)] = 2;
    }
  const double pixelArea = volume.spacing.x * volume.spacing.y;
  std::vector<Pixel> kept, piece;
  for (int j0 = 0; j0 < rows; ++j0)
    for (int i0 = 0; i0 < columns; ++i0) {
      if (mask[at(i0, j0)] != 1) continue;
      piece.assign(1, {i0, j0});
      mask[at(i0, j0)] = 3;
      for (size_t n = 0; n < piece.size(); ++n)
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int i = piece[n].i + di, j = piece[n].j + dj;
            if (i < 0 || j < 0 || i >= columns || j >= rows || mask[at(i, j)] != 1) continue;
            mask[at(i, j)] = 3;
            piece.push_back({i, j});
          }
      if (static_cast<double>(piece.size()) * pixelArea >= o.minPieceAreaMm2) kept.insert(kept.end(), piece.begin(), piece.end());
    }
  return kept;
}

// b = p0 + p1·(a − ā) + p2·(a − ā)², least squares; (a, b) = (x, y) or (y, x) of the slice in mm.
struct ArchParabola {
  bool swapped = false;
  double mean = 0, p0 = 0, p1 = 0, p2 = 0, rms = 0;
  double at(double a) const {
    const double t = a - mean;
    return p0 + p1 * t + p2 * t * t;
  }
};

bool solve3(std::array<std::array<double, 4>, 3> m, std::array<double, 3>& x) {
  for (int c = 0; c < 3; ++c) {
    int pivot = c;
    for (int r = c + 1; r < 3; ++r)
      if (std::abs(m[static_cast<size_t>(r)][static_cast<size_t>(c)]) > std::abs(m[static_cast<size_t>(pivot)][static_cast<size_t>(c)])) pivot = r;
    std::swap(m[static_cast<size_t>(c)], m[static_cast<size_t>(pivot)]);
    const double d = m[static_cast<size_t>(c)][static_cast<size_t>(c)];
    if (std::abs(d) < 1e-12) return false;
    for (int r = 0; r < 3; ++r) {
      if (r == c) continue;
      const double f = m[static_cast<size_t>(r)][static_cast<size_t>(c)] / d;
      for (int k = c; k < 4; ++k) m[static_cast<size_t>(r)][static_cast<size_t>(k)] -= f * m[static_cast<size_t>(c)][static_cast<size_t>(k)];
    }
  }
  for (int c = 0; c < 3; ++c) x[static_cast<size_t>(c)] = m[static_cast<size_t>(c)][3] / m[static_cast<size_t>(c)][static_cast<size_t>(c)];
  return true;
}

std::optional<ArchParabola> fitParabola(const std::vector<Vec2>& ab, bool swapped) {
  ArchParabola f;
  f.swapped = swapped;
  for (const Vec2& q : ab) f.mean += q.x;
  f.mean /= static_cast<double>(ab.size());
  std::array<double, 5> s{};  // sums of t^0..t^4
  std::array<double, 3> r{};  // sums of b·t^0..t^2
  for (const Vec2& q : ab) {
    const double t = q.x - f.mean;
    double tp = 1;
    for (size_t n = 0; n < 5; ++n) {
      s[n] += tp;
      if (n < 3) r[n] += q.y * tp;
      tp *= t;
    }
  }
  std::array<std::array<double, 4>, 3> m{};
  for (size_t row = 0; row < 3; ++row) {
    for (size_t c = 0; c < 3; ++c) m[row][c] = s[row + c];
    m[row][3] = r[row];
  }
  std::array<double, 3> p{};
  if (!solve3(m, p)) return std::nullopt;
  f.p0 = p[0], f.p1 = p[1], f.p2 = p[2];
  double e = 0;
  for (const Vec2& q : ab) e += (q.y - f.at(q.x)) * (q.y - f.at(q.x));
  f.rms = std::sqrt(e / static_cast<double>(ab.size()));
  return f;
}

// The curve sampled finely by arc length over [a0, a1].
struct CurveSamples {
  std::vector<Vec2> points;  // (a, b)
  std::vector<double> arc;   // cumulative length, mm
};

CurveSamples sampleCurve(const ArchParabola& f, double a0, double a1, double step) {
  CurveSamples c;
  const int n = std::max(2, static_cast<int>(std::ceil((a1 - a0) / step)) + 1);
  for (int s = 0; s < n; ++s) {
    const double a = a0 + (a1 - a0) * s / (n - 1);
    c.points.push_back({a, f.at(a)});
    c.arc.push_back(s == 0 ? 0.0 : c.arc.back() + norm(c.points.back() - c.points[c.points.size() - 2]));
  }
  return c;
}

double arcOf(const CurveSamples& c, Vec2 q) {
  auto d2 = [&](size_t s) { const Vec2 d = c.points[s] - q; return dot(d, d); };
  const size_t coarse = 10;
  size_t best = 0;
  for (size_t s = 0; s < c.points.size(); s += coarse)
    if (d2(s) < d2(best)) best = s;
  const size_t lo = best > coarse ? best - coarse : 0, hi = std::min(c.points.size() - 1, best + coarse);
  for (size_t s = lo; s <= hi; ++s)
    if (d2(s) < d2(best)) best = s;
  return c.arc[best];
}

struct Segment {
  int first = 0, last = 0;  // bins, inclusive
};

// Runs of plaster along the curve split at their necks.
std::vector<Segment> toothSegments(const std::vector<double>& t, const GridProposalOptions& o) {
  const int n = static_cast<int>(t.size());
  const int window = std::max(1, static_cast<int>(std::lround(o.neckWindowMm / o.binMm)));
  const int group = std::max(1, static_cast<int>(std::lround(2.0 / o.binMm)));
  std::vector<Segment> segments;
  int b = 0;
  while (b < n) {
    while (b < n && t[static_cast<size_t>(b)] <= 0) ++b;
    if (b == n) break;
    int e = b;
    while (e + 1 < n && t[static_cast<size_t>(e + 1)] > 0) ++e;
    std::vector<int> necks;
    for (int m = b + 1; m < e; ++m) {
      const double v = t[static_cast<size_t>(m)];
      if (v > t[static_cast<size_t>(m - 1)] || v > t[static_cast<size_t>(m + 1)]) continue;
      double left = 0, right = 0;
      for (int q = std::max(b, m - window); q < m; ++q) left = std::max(left, t[static_cast<size_t>(q)]);
      for (int q = m + 1; q <= std::min(e, m + window); ++q) right = std::max(right, t[static_cast<size_t>(q)]);
      if (v > o.neckRatio * std::min(left, right)) continue;
      if (!necks.empty() && m - necks.back() < group) {
        if (v < t[static_cast<size_t>(necks.back())]) necks.back() = m;
        continue;
      }
      necks.push_back(m);
    }
    int start = b;
    for (int m : necks) {
      segments.push_back({start, m});
      start = m + 1;
    }
    segments.push_back({start, e});
    b = e + 1;
  }
  return segments;
}

batch::KeyImage proposeOnSlice(const Volume& volume, batch::Arch jaw, int plasterHu, const CastLevels& levels, int k,
                               const GridProposalOptions& o) {
  batch::KeyImage key{jaw, k, {}};
  const std::string where = keyImageWhere(key) + " (proposed)";
  const std::vector<Pixel> pixels = archPixels(volume, k, plasterHu, o);
  if (pixels.size() < 20) throwBadInput(where, "no arch of crowns on this slice to propose a grid from");
  const double sx = volume.spacing.x, sy = volume.spacing.y;
  std::vector<Vec2> xy, yx;
  for (const Pixel& p : pixels) {
    xy.push_back({p.i * sx, p.j * sy});
    yx.push_back({p.j * sy, p.i * sx});
  }
  const auto byColumns = fitParabola(xy, false), byRows = fitParabola(yx, true);
  if (!byColumns && !byRows) throwBadInput(where, "the crowns do not follow an arch");
  const ArchParabola f = !byRows || (byColumns && byColumns->rms <= byRows->rms) ? *byColumns : *byRows;
  const std::vector<Vec2>& ab = f.swapped ? yx : xy;
  if (std::abs(f.p2) < 1e-4) throwBadInput(where, "the crowns do not follow a curved arch");
  double a0 = 1e300, a1 = -1e300;
  for (const Vec2& q : ab) a0 = std::min(a0, q.x), a1 = std::max(a1, q.x);
  const CurveSamples curve = sampleCurve(f, a0 - 1, a1 + 1, 0.05);

  std::vector<int> bins(pixels.size());
  const int binCount = static_cast<int>(std::ceil(curve.arc.back() / o.binMm)) + 1;
  std::vector<double> thickness(static_cast<size_t>(binCount), 0.0);
  for (size_t p = 0; p < pixels.size(); ++p) {
    bins[p] = std::min(binCount - 1, static_cast<int>(arcOf(curve, ab[p]) / o.binMm));
    thickness[static_cast<size_t>(bins[p])] += sx * sy / o.binMm;
  }
  // Light [1 2 1] smoothing against pixel quantisation; zero stays zero (gaps stay gaps).
  std::vector<double> smooth = thickness;
  for (int b = 1; b + 1 < binCount; ++b)
    if (thickness[static_cast<size_t>(b)] > 0)
      smooth[static_cast<size_t>(b)] = 0.25 * thickness[static_cast<size_t>(b - 1)] + 0.5 * thickness[static_cast<size_t>(b)] +
                                       0.25 * thickness[static_cast<size_t>(b + 1)];
  std::vector<Segment> segments;
  for (const Segment& s : toothSegments(smooth, o)) {
    double area = 0;
    for (int b = s.first; b <= s.last; ++b) area += thickness[static_cast<size_t>(b)] * o.binMm;
    if ((s.last - s.first + 1) * o.binMm >= o.minToothLengthMm && area >= o.minToothAreaMm2) segments.push_back(s);
  }
  if (segments.empty()) throwBadInput(where, "no tooth found along the arch");

  // The midline: the boundary between teeth nearest the curve's vertex (within 3 mm), else the vertex.
  const double vertexArc = arcOf(curve, {f.mean - f.p1 / (2 * f.p2), f.at(f.mean - f.p1 / (2 * f.p2))});
  double midline = vertexArc, nearest = 3.0;
  for (size_t s = 0; s + 1 < segments.size(); ++s) {
    const double boundary = 0.5 * (segments[s].last + 1 + segments[s + 1].first) * o.binMm;
    if (std::abs(boundary - vertexArc) < nearest) nearest = std::abs(boundary - vertexArc), midline = boundary;
  }
  auto patientAt = [&](Vec2 q) {
    const double i = (f.swapped ? q.y : q.x) / sx, j = (f.swapped ? q.x : q.y) / sy;
    return volume.toPatient(i, j, k);
  };
  auto curveAt = [&](double arc) {
    const size_t s = static_cast<size_t>(std::lower_bound(curve.arc.begin(), curve.arc.end(), arc) - curve.arc.begin());
    return curve.points[std::min(s, curve.points.size() - 1)];
  };
  const Vec3 vertex = patientAt(curveAt(vertexArc));
  const Vec3 ends = (patientAt({a0, f.at(a0)}) + patientAt({a1, f.at(a1)})) * 0.5;
  const Vec3 anterior = normalized(vertex - ends);
  const Vec3 crownDirection = volume.axes[2] * static_cast<double>(levels.crownStep);
  const Vec3 superior = jaw == batch::Arch::Maxillary ? -crownDirection : crownDirection;
  const Vec3 left = cross(-anterior, superior);
  const Vec3 midPoint = patientAt(curveAt(midline));

  struct Found {
    int side;
    double fromMidline;
    int i0, i1, j0, j1;
  };
  std::vector<Found> teeth;
  for (const Segment& s : segments) {
    Found t{0, 0, volume.size[0], -1, volume.size[1], -1};
    double ci = 0, cj = 0, count = 0;
    for (size_t p = 0; p < pixels.size(); ++p) {
      if (bins[p] < s.first || bins[p] > s.last) continue;
      t.i0 = std::min(t.i0, pixels[p].i), t.i1 = std::max(t.i1, pixels[p].i);
      t.j0 = std::min(t.j0, pixels[p].j), t.j1 = std::max(t.j1, pixels[p].j);
      ci += pixels[p].i, cj += pixels[p].j, ++count;
    }
    const Vec3 centre = volume.toPatient(ci / count, cj / count, k);
    t.side = dot(centre - midPoint, left) > 0 ? 1 : -1;
    t.fromMidline = std::abs(0.5 * (s.first + s.last + 1) * o.binMm - midline);
    teeth.push_back(t);
  }
  std::sort(teeth.begin(), teeth.end(), [](const Found& a, const Found& b) { return a.fromMidline < b.fromMidline; });
  const double mi = o.cellMarginMm / sx, mj = o.cellMarginMm / sy;
  for (int side : {-1, 1}) {
    int position = 0;
    for (const Found& t : teeth) {
      if (t.side != side) continue;
      if (++position > 8)
        throwBadInput(where, "more than 8 teeth found on the patient's " + std::string(side > 0 ? "left" : "right") +
                                 " side of the midline");
      batch::ToothCell cell;
      cell.fdi = permanentQuadrant(jaw, side) * 10 + position;
      cell.column = std::max(0.0, std::floor(t.i0 - mi));
      cell.row = std::max(0.0, std::floor(t.j0 - mj));
      cell.width = std::min(static_cast<double>(volume.size[0]), std::ceil(t.i1 + 1 + mi)) - cell.column;
      cell.height = std::min(static_cast<double>(volume.size[1]), std::ceil(t.j1 + 1 + mj)) - cell.row;
      key.cells.push_back(cell);
    }
  }
  std::sort(key.cells.begin(), key.cells.end(), [](const auto& a, const auto& b) { return a.fdi < b.fdi; });
  return key;
}

}  // namespace

batch::KeyImage proposeToothGrid(const Volume& volume, batch::Arch jaw, int plasterHu, const CastLevels& levels,
                                 const GridProposalOptions& o) {
  // Every slice of the window gets a proposal; the number of teeth found most often wins
  // (one slice may split a crown at a false neck, or merge two still standing in the base),
  // and among the slices with that many, the middle of the longest run.
  const int steps = std::max(1, static_cast<int>(std::lround(o.searchMm / std::abs(volume.spacing.z))));
  std::vector<std::optional<batch::KeyImage>> proposals;
  std::optional<Error> firstError;
  size_t most = 0;
  for (int n = 1; n <= steps; ++n) {
    const int k = levels.baseEdge + n * levels.crownStep;
    if (k < 0 || k >= volume.size[2] || (k - levels.crownEnd) * levels.crownStep > 0) break;
    try {
      proposals.push_back(proposeOnSlice(volume, jaw, plasterHu, levels, k, o));
      most = std::max(most, proposals.back()->cells.size());
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::BadInput) throw;
      if (!firstError) firstError = e;
      proposals.push_back(std::nullopt);
    }
  }
  if (most == 0) {
    if (firstError) throw *firstError;
    throwBadInput("<tooth-grid> (proposed)", "no slice beyond the base to propose a grid on");
  }
  std::map<size_t, int> votes;
  for (const auto& p : proposals)
    if (p) ++votes[p->cells.size()];
  size_t common = 0;
  int best = 0;
  for (const auto& [count, n] : votes)
    if (n >= best) best = n, common = count;  // ties: the larger count
  size_t bestStart = 0, bestLength = 0;
  for (size_t n = 0; n < proposals.size();) {
    if (!proposals[n] || proposals[n]->cells.size() != common) {
      ++n;
      continue;
    }
    size_t e = n;
    while (e < proposals.size() && proposals[e] && proposals[e]->cells.size() == common) ++e;
    if (e - n > bestLength) bestStart = n, bestLength = e - n;
    n = e;
  }
  return *proposals[bestStart + (bestLength - 1) / 2];
}

}  // namespace divitor::ortho
