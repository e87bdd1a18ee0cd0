#include "core/ortho/tooth_grid_proposal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/error/error.h"
#include "core/ortho/quadrant_numbering.h"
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

// One slice's grid and where its teeth stand: the centres along the arch, signed by side
// (mm from the midline, + the patient's left).
struct SliceProposal {
  batch::KeyImage key;
  std::vector<std::pair<int, double>> centres;  // (FDI, centre), sorted
  double meanCost = 0;                          // of the numbering, per tooth
};

// The arch's medial curve, one for every slice, so that places along it compare across
// slices: fitted to the plaster of all the slices tried.
struct ArchCurve {
  ArchParabola f;
  double a0 = 0, a1 = 0;  // extent of the plaster along a
  CurveSamples curve;
  Vec2 ab(const Pixel& p, const Volume& v) const {
    return f.swapped ? Vec2{p.j * v.spacing.y, p.i * v.spacing.x} : Vec2{p.i * v.spacing.x, p.j * v.spacing.y};
  }
};

ArchCurve fitArchCurve(const Volume& volume, const std::vector<std::vector<Pixel>>& slices, const std::string& where) {
  std::vector<Vec2> xy, yx;
  for (const auto& pixels : slices)
    for (const Pixel& p : pixels) {
      xy.push_back({p.i * volume.spacing.x, p.j * volume.spacing.y});
      yx.push_back({p.j * volume.spacing.y, p.i * volume.spacing.x});
    }
  if (xy.size() < 20) throwBadInput(where, "no arch of crowns beyond the base to propose a grid from");
  const auto byColumns = fitParabola(xy, false), byRows = fitParabola(yx, true);
  if (!byColumns && !byRows) throwBadInput(where, "the crowns do not follow an arch");
  ArchCurve c;
  c.f = !byRows || (byColumns && byColumns->rms <= byRows->rms) ? *byColumns : *byRows;
  if (std::abs(c.f.p2) < 1e-4) throwBadInput(where, "the crowns do not follow a curved arch");
  const std::vector<Vec2>& ab = c.f.swapped ? yx : xy;
  c.a0 = 1e300, c.a1 = -1e300;
  for (const Vec2& q : ab) c.a0 = std::min(c.a0, q.x), c.a1 = std::max(c.a1, q.x);
  c.curve = sampleCurve(c.f, c.a0 - 1, c.a1 + 1, 0.05);
  return c;
}

SliceProposal proposeOnSlice(const Volume& volume, batch::Arch jaw, const CastLevels& levels, int k,
                             const std::vector<Pixel>& pixels, const ArchCurve& arch, const GridProposalOptions& o) {
  SliceProposal proposal{{jaw, k, {}}, {}};
  batch::KeyImage& key = proposal.key;
  const std::string where = keyImageWhere(key) + " (proposed)";
  if (pixels.size() < 20) throwBadInput(where, "no arch of crowns on this slice to propose a grid from");
  const double sx = volume.spacing.x, sy = volume.spacing.y;
  const ArchParabola& f = arch.f;
  const double a0 = arch.a0, a1 = arch.a1;
  const CurveSamples& curve = arch.curve;
  std::vector<Vec2> ab;
  ab.reserve(pixels.size());
  for (const Pixel& p : pixels) ab.push_back(arch.ab(p, volume));

  std::vector<int> bins(pixels.size());
  const int binCount = static_cast<int>(std::ceil(curve.arc.back() / o.binMm)) + 1;
  std::vector<double> thickness(static_cast<size_t>(binCount), 0.0);
  for (size_t p = 0; p < pixels.size(); ++p) {
    bins[p] = std::min(binCount - 1, static_cast<int>(arcOf(curve, ab[p]) / o.binMm));
    thickness[static_cast<size_t>(bins[p])] += sx * sy / o.binMm;
  }
  // Positions along the arch are measured along the plaster's own medial line (the
  // polyline through each bin's centroid, lightly smoothed), not along the fitted curve:
  // a curve lying lingual or buccal of the crowns would shorten or lengthen them where the
  // arch bends most (the incisors). edge[b] is the position of bin b's start, mm.
  std::vector<Vec2> centroid(static_cast<size_t>(binCount), Vec2{0, 0});
  std::vector<double> count(static_cast<size_t>(binCount), 0);
  for (size_t p = 0; p < pixels.size(); ++p) {
    centroid[static_cast<size_t>(bins[p])] = centroid[static_cast<size_t>(bins[p])] + ab[p];
    count[static_cast<size_t>(bins[p])] += 1;
  }
  std::vector<Vec2> line(static_cast<size_t>(binCount), Vec2{0, 0});
  for (int b = 0; b < binCount; ++b) {
    Vec2 sum{0, 0};
    double n = 0;
    for (int q = std::max(0, b - 2); q <= std::min(binCount - 1, b + 2); ++q) sum = sum + centroid[static_cast<size_t>(q)], n += count[static_cast<size_t>(q)];
    line[static_cast<size_t>(b)] = count[static_cast<size_t>(b)] > 0 ? sum * (1.0 / n) : Vec2{0, 0};
  }
  std::vector<double> edge(static_cast<size_t>(binCount) + 1, 0.0);
  for (int b = 0; b < binCount; ++b) {
    const bool both = b > 0 && count[static_cast<size_t>(b)] > 0 && count[static_cast<size_t>(b - 1)] > 0;
    edge[static_cast<size_t>(b) + 1] =
        edge[static_cast<size_t>(b)] + (both ? norm(line[static_cast<size_t>(b)] - line[static_cast<size_t>(b - 1)]) : o.binMm);
  }
  auto centreMm = [&](int b) { return 0.5 * (edge[static_cast<size_t>(b)] + edge[static_cast<size_t>(b) + 1]); };
  auto arcToMm = [&](double arc) {
    const double q = std::clamp(arc / o.binMm, 0.0, static_cast<double>(binCount));
    const int b = std::min(binCount - 1, static_cast<int>(q));
    return edge[static_cast<size_t>(b)] + (q - b) * (edge[static_cast<size_t>(b) + 1] - edge[static_cast<size_t>(b)]);
  };
  // A gap narrower than a pixel between plaster on both sides is no gap: where the arch
  // bends, pixels on its inside spread over more arc than they cover and leave a bin empty.
  const double pixel = std::max(sx, sy);
  for (int b = 1; b + 1 < binCount; ++b) {
    if (thickness[static_cast<size_t>(b)] > 0 || thickness[static_cast<size_t>(b - 1)] <= 0) continue;
    int e = b;
    while (e + 1 < binCount && thickness[static_cast<size_t>(e + 1)] <= 0) ++e;
    if (e + 1 < binCount && (e - b + 1) * o.binMm < pixel)
      for (int q = b; q <= e; ++q)
        thickness[static_cast<size_t>(q)] = 0.5 * (thickness[static_cast<size_t>(b - 1)] + thickness[static_cast<size_t>(e + 1)]);
    b = e;
  }
  // Light [1 2 1] smoothing against pixel quantisation; zero stays zero (gaps stay gaps).
  std::vector<double> smooth = thickness;
  for (int b = 1; b + 1 < binCount; ++b)
    if (thickness[static_cast<size_t>(b)] > 0)
      smooth[static_cast<size_t>(b)] = 0.25 * thickness[static_cast<size_t>(b - 1)] + 0.5 * thickness[static_cast<size_t>(b)] +
                                       0.25 * thickness[static_cast<size_t>(b + 1)];
  // Plaster wider across the arch than any crown is the base (or a palate) in this slice,
  // not teeth: a gap in the profile.
  for (double& t : smooth)
    if (t > o.maxAcrossMm) t = 0;
  // Runs of plaster along the curve (specks dropped) and the candidate necks inside them.
  const int window = std::max(1, static_cast<int>(std::lround(o.neckWindowMm / o.binMm)));
  const int group = std::max(1, static_cast<int>(std::lround(2.0 / o.binMm)));
  struct Neck {
    int bin;
    double ratio;
  };
  struct Run {
    int first, last;  // bins, inclusive
    std::vector<Neck> necks;
  };
  std::vector<Run> runs;
  for (int b = 0; b < binCount;) {
    if (smooth[static_cast<size_t>(b)] <= 0) {
      ++b;
      continue;
    }
    int e = b;
    while (e + 1 < binCount && smooth[static_cast<size_t>(e + 1)] > 0) ++e;
    double area = 0;
    for (int q = b; q <= e; ++q) area += thickness[static_cast<size_t>(q)] * o.binMm;
    if (edge[static_cast<size_t>(e) + 1] - edge[static_cast<size_t>(b)] >= o.minToothLengthMm && area >= o.minToothAreaMm2) {
      Run run{b, e, {}};
      for (int q = b + 1; q < e; ++q) {
        const double v = smooth[static_cast<size_t>(q)];
        if (v > smooth[static_cast<size_t>(q - 1)] || v > smooth[static_cast<size_t>(q + 1)]) continue;
        double left = 0, right = 0;
        for (int w = std::max(b, q - window); w < q; ++w) left = std::max(left, smooth[static_cast<size_t>(w)]);
        for (int w = q + 1; w <= std::min(e, q + window); ++w) right = std::max(right, smooth[static_cast<size_t>(w)]);
        const double ratio = v / std::max(1e-9, std::min(left, right));
        if (ratio >= o.neckCandidateRatio) continue;
        if (!run.necks.empty() && q - run.necks.back().bin < group) {
          if (ratio < run.necks.back().ratio) run.necks.back() = {q, ratio};
          continue;
        }
        run.necks.push_back({q, ratio});
      }
      runs.push_back(std::move(run));
    }
    b = e + 1;
  }
  if (runs.empty()) throwBadInput(where, "no tooth found along the arch");

  auto patientAt = [&](Vec2 q) {
    const double i = (f.swapped ? q.y : q.x) / sx, j = (f.swapped ? q.x : q.y) / sy;
    return volume.toPatient(i, j, k);
  };
  auto curveAt = [&](double arc) {
    const size_t s = static_cast<size_t>(std::lower_bound(curve.arc.begin(), curve.arc.end(), arc) - curve.arc.begin());
    return curve.points[std::min(s, curve.points.size() - 1)];
  };
  const double vertexCurveArc = arcOf(curve, {f.mean - f.p1 / (2 * f.p2), f.at(f.mean - f.p1 / (2 * f.p2))});
  const double vertexArc = arcToMm(vertexCurveArc);
  const Vec3 vertex = patientAt(curveAt(vertexCurveArc));
  const Vec3 ends = (patientAt({a0, f.at(a0)}) + patientAt({a1, f.at(a1)})) * 0.5;
  const Vec3 anterior = normalized(vertex - ends);
  const Vec3 crownDirection = volume.axes[2] * static_cast<double>(levels.crownStep);
  const Vec3 superior = jaw == batch::Arch::Maxillary ? -crownDirection : crownDirection;
  const Vec3 left = cross(-anterior, superior);
  // +1 when increasing arc runs towards the patient's left.
  const int leftward = dot(patientAt(curveAt(std::min(curve.arc.back(), vertexCurveArc + 5.0))) - vertex, left) > 0 ? 1 : -1;

  // One side's runs and necks in mm from a midline, cut into numbered teeth.
  auto numberSide = [&](double midline, int side, double scale) {
    const int dir = side * leftward;  // +1: this side lies at increasing arc
    std::vector<ProfileRun> profile;
    for (const Run& r : runs) {
      double lo = edge[static_cast<size_t>(r.first)], hi = edge[static_cast<size_t>(r.last) + 1];
      double nearMm = dir > 0 ? lo - midline : midline - hi, farMm = dir > 0 ? hi - midline : midline - lo;
      if (farMm <= 0) continue;
      nearMm = std::max(0.0, nearMm);
      ProfileRun pr{nearMm, farMm, {}, {}};
      for (int b = r.first; b <= r.last; ++b) {
        const double at = dir * (centreMm(b) - midline);
        const double length = edge[static_cast<size_t>(b) + 1] - edge[static_cast<size_t>(b)];
        if (at >= nearMm && at < farMm) pr.across.push_back({at, smooth[static_cast<size_t>(b)] * o.binMm / std::max(1e-9, length)});
      }
      std::sort(pr.across.begin(), pr.across.end());
      for (const Neck& n : r.necks) {
        const double at = dir * (centreMm(n.bin) - midline);
        if (at > nearMm + 0.5 * o.binMm && at < farMm - 0.5 * o.binMm) pr.necks.push_back({at, n.ratio});
      }
      std::sort(pr.necks.begin(), pr.necks.end(), [](const auto& x, const auto& y) { return x.atMm < y.atMm; });
      profile.push_back(std::move(pr));
    }
    std::sort(profile.begin(), profile.end(), [](const auto& x, const auto& y) { return x.nearMm < y.nearMm; });
    QuadrantNumberingOptions numbering;
    numbering.sizeScale = scale;
    return numberQuadrant(profile, jaw, numbering);
  };
  // The midline: of the gaps and necks within midlineSearchMm of the curve's vertex (and the
  // vertex itself), the one whose two quadrants are cut and numbered at least cost. The
  // teeth's own sizes tell it: a midline one incisor off leaves a molar where a premolar
  // should stand.
  // A gap offers its middle (a diastema between the central incisors) and both its ends:
  // a missing central incisor's space lies wholly on its own side of the midline.
  std::vector<double> candidates{vertexArc};
  for (size_t r = 0; r < runs.size(); ++r) {
    if (r + 1 < runs.size()) {
      const double from = edge[static_cast<size_t>(runs[r].last) + 1], to = edge[static_cast<size_t>(runs[r + 1].first)];
      candidates.insert(candidates.end(), {from, 0.5 * (from + to), to});
    }
    for (const Neck& n : runs[r].necks) candidates.push_back(centreMm(n.bin));
  }
  double midline = vertexArc, bestCost = std::numeric_limits<double>::infinity();
  QuadrantNumbering sides[2];
  // The dentition's size scale is chosen with it (both quadrants share it), in steps of
  // half its sigma.
  std::vector<double> scales;
  for (double s = 1 - o.sizeScaleRange; s <= 1 + o.sizeScaleRange + 1e-9; s += 0.5 * o.sizeScaleSigma) scales.push_back(s);
  for (double m : candidates) {
    if (std::abs(m - vertexArc) > o.midlineSearchMm) continue;
    for (double scale : scales) {
      QuadrantNumbering right = numberSide(m, -1, scale), leftSide = numberSide(m, 1, scale);
      // The arch is near symmetric: a midline far from the curve's vertex costs.
      const double off = (m - vertexArc) / o.midlineSigmaMm, size = (scale - 1) / o.sizeScaleSigma;
      const double cost = right.cost + leftSide.cost + off * off + size * size;
      if (cost < bestCost) bestCost = cost, midline = m, sides[0] = std::move(right), sides[1] = std::move(leftSide);
    }
  }

  // How well the pieces fit teeth on average (widths, spaces, necks): a slice where a ridge
  // or the base still joins the crowns fits far worse than one through the crowns.
  const size_t pieces = sides[0].teeth.size() + sides[1].teeth.size();
  proposal.meanCost = pieces > 0 ? bestCost / static_cast<double>(pieces) : std::numeric_limits<double>::infinity();
  const double mi = o.cellMarginMm / sx, mj = o.cellMarginMm / sy;
  for (int side : {-1, 1}) {
    const int dir = side * leftward;
    const std::vector<QuadrantTooth>& placed = sides[side > 0 ? 1 : 0].teeth;
    if (placed.empty() && !std::isfinite(bestCost))
      throwBadInput(where, "the plaster on the patient's " + std::string(side > 0 ? "left" : "right") +
                               " side of the midline cannot be cut into at most 8 teeth");
    for (const QuadrantTooth& t : placed) {
      // A piece far longer than any tooth is plaster that does not stand apart into teeth
      // on this slice (a ridge, the base beside a tilted face): no cell.
      if (t.farMm - t.nearMm > o.maxToothShare * typicalMesiodistalMm(jaw, t.position)) continue;
      int i0 = volume.size[0], i1 = -1, j0 = volume.size[1], j1 = -1;
      for (size_t p = 0; p < pixels.size(); ++p) {
        const double at = dir * (centreMm(bins[p]) - midline);
        if (at < t.nearMm || at >= t.farMm) continue;
        i0 = std::min(i0, pixels[p].i), i1 = std::max(i1, pixels[p].i);
        j0 = std::min(j0, pixels[p].j), j1 = std::max(j1, pixels[p].j);
      }
      if (i1 < 0) continue;
      batch::ToothCell cell;
      cell.fdi = permanentQuadrant(jaw, side) * 10 + t.position;
      cell.column = std::max(0.0, std::floor(i0 - mi));
      cell.row = std::max(0.0, std::floor(j0 - mj));
      cell.width = std::min(static_cast<double>(volume.size[0]), std::ceil(i1 + 1 + mi)) - cell.column;
      cell.height = std::min(static_cast<double>(volume.size[1]), std::ceil(j1 + 1 + mj)) - cell.row;
      key.cells.push_back(cell);
      proposal.centres.push_back({cell.fdi, side * 0.5 * (t.nearMm + t.farMm)});
    }
  }
  std::sort(key.cells.begin(), key.cells.end(), [](const auto& a, const auto& b) { return a.fdi < b.fdi; });
  std::sort(proposal.centres.begin(), proposal.centres.end());
  return proposal;
}

}  // namespace

batch::KeyImage proposeToothGrid(const Volume& volume, batch::Arch jaw, int plasterHu, const CastLevels& levels,
                                 const GridProposalOptions& o) {
  // Every slice from the base to the highest tip gets a proposal; among those that stand
  // at least two teeth apart, the one kept has the best-supported teeth: a tooth is there
  // on most slices through the crowns, while a false neck or a split cusp shows on few.
  std::vector<SliceProposal> proposals;
  std::optional<Error> firstError;
  std::vector<int> slices;
  std::vector<std::vector<Pixel>> pixels;
  for (int k = levels.baseEdge + levels.crownStep; k >= 0 && k < volume.size[2] && (k - levels.crownEnd) * levels.crownStep <= 0;
       k += levels.crownStep) {
    slices.push_back(k);
    pixels.push_back(archPixels(volume, k, plasterHu, o));
  }
  // The curve from the crowns' middle levels: the base's tilted face just beyond the slab
  // and the tallest crowns' tips alone would pull it off the arch of the crowns.
  const size_t third = pixels.size() / 3;
  const std::vector<std::vector<Pixel>> middle(pixels.begin() + static_cast<long>(third),
                                               pixels.end() - static_cast<long>(third));
  const ArchCurve arch = fitArchCurve(volume, middle.empty() ? pixels : middle, "<tooth-grid> (proposed)");
  for (size_t n = 0; n < slices.size(); ++n) {
    const int k = slices[n];
    try {
      SliceProposal p = proposeOnSlice(volume, jaw, levels, k, pixels[n], arch, o);
      if (p.centres.size() >= 2) proposals.push_back(std::move(p));
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::BadInput) throw;
      if (!firstError) firstError = e;
    }
  }
  if (proposals.empty()) {
    if (firstError) throw *firstError;
    throwBadInput("<tooth-grid> (proposed)", "no slice beyond the base stands two teeth apart to propose a grid on");
  }
  // Only slices whose pieces fit teeth nearly as well as the best slice's are crown levels.
  double bestFit = std::numeric_limits<double>::infinity();
  for (const SliceProposal& p : proposals) bestFit = std::min(bestFit, p.meanCost);
  std::erase_if(proposals, [&](const SliceProposal& p) { return p.meanCost > o.maxCostRatio * std::max(bestFit, 1.0); });
  // A tooth's support: the slices that have the same tooth (its FDI number, within matchMm
  // along the arch). A slice scores the support of its teeth beyond minSupport of the
  // slices: a tooth that few slices show (a false split, a cusp) costs, one most show adds.
  const double floor = o.minSupport * static_cast<double>(proposals.size());
  std::vector<double> scores(proposals.size(), 0);
  for (size_t a = 0; a < proposals.size(); ++a) {
    for (const auto& [fdi, x] : proposals[a].centres) {
      double support = 0;
      for (const SliceProposal& b : proposals) {
        const auto it = std::lower_bound(b.centres.begin(), b.centres.end(), std::pair{fdi, x - o.matchMm});
        if (it != b.centres.end() && it->first == fdi && it->second <= x + o.matchMm) support += 1;
      }
      scores[a] += support - floor;
    }
  }
  // The run of slices scoring near the best that lies nearest the base: its sections are
  // the crowns' fullest; its middle keeps clear of a tilted base face at its start.
  const double top = *std::max_element(scores.begin(), scores.end());
  auto near = [&](size_t a) { return scores[a] >= top - o.nearBestShare * std::abs(top); };
  size_t first = 0;
  while (!near(first)) ++first;
  size_t last = first;
  while (last + 1 < proposals.size() && near(last + 1)) ++last;
  const size_t best = first + (last - first) / 2;
  return proposals[best].key;
}

}  // namespace divitor::ortho
