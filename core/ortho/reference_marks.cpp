#include "core/ortho/reference_marks.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "core/error/error.h"
#include "core/ortho/cast_levels.h"

namespace divitor::ortho {

namespace {

std::string fmt(double v, int decimals = 2) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

struct VoxelIndex {
  int i, j, k;
};

// Quartiles of a slice's HU on two circles (radii r0, r1 voxels, 32 points each) around
// (ci, cj): the local background, robust to streak lines crossing the circles.
struct RingStats {
  double median = 0;
  double plasterShare = 1;  // of the samples between the cast threshold and the metal threshold
  int count = 0;
};

RingStats ringStats(const Volume& v, int k, double ci, double cj, double r0, double r1, const MarkDetectionOptions& o) {
  double samples[64];
  int n = 0;
  for (const double r : {r0, r1})
    for (int a = 0; a < 32; ++a) {
      const double t = (a + (r == r1 ? 0.5 : 0.0)) * std::numbers::pi / 16;
      const int i = static_cast<int>(std::lround(ci + r * std::cos(t))), j = static_cast<int>(std::lround(cj + r * std::sin(t)));
      if (i < 0 || j < 0 || i >= v.size[0] || j >= v.size[1]) continue;
      samples[n++] = v.at(i, j, k);
    }
  RingStats s;
  s.count = n;
  if (n < 16) return s;
  int plaster = 0;
  for (int a = 0; a < n; ++a) plaster += samples[a] > o.castThresholdHu && samples[a] <= o.metalThresholdHu;
  s.plasterShare = static_cast<double>(plaster) / n;
  std::nth_element(samples, samples + n / 2, samples + n);
  s.median = samples[n / 2];
  return s;
}

// A voxel stands in air when less than a quarter of its ring (1.5-2.5 mm, clear of a
// needle's own section) is plaster (between the cast and metal thresholds; metal is no
// plaster, so a wide metal part stands in air too): streak lines cover less of a ring
// than that, plaster behind a streak more.
class AirTest {
 public:
  AirTest(const Volume& v, const MarkDetectionOptions& o)
      : v_(v), o_(o), r0_(1.5 / std::min(v.spacing.x, v.spacing.y)), r1_(2.5 / std::min(v.spacing.x, v.spacing.y)) {}
  bool operator()(const VoxelIndex& p) const {
    return ringStats(v_, p.k, p.i, p.j, r0_, r1_, o_).plasterShare < 0.25;
  }

 private:
  const Volume& v_;
  const MarkDetectionOptions& o_;
  double r0_, r1_;
};

// 26-connected components of the metal standing in air (sorted linear indices: neighbour
// lookup by binary search keeps memory at the metal voxels, not the volume). Streaks make
// both errors of a plain metal threshold: bright lines over plaster pass it (sheets through
// the needle's section across the base and crowns) and dark ones cut the needle below it.
// So a seed is a voxel above metalThresholdHu standing in air, and a component grows from
// its seeds through the voxels above metalEdgeHu standing in air (the needle's own edge
// level, above any single streak line over air).
std::vector<std::vector<VoxelIndex>> metalComponents(const Volume& v, const MarkDetectionOptions& o) {
  const size_t nx = static_cast<size_t>(v.size[0]), ny = static_cast<size_t>(v.size[1]);
  auto toIndex = [&](size_t n) {
    return VoxelIndex{static_cast<int>(n % nx), static_cast<int>((n / nx) % ny), static_cast<int>(n / (nx * ny))};
  };
  const AirTest inAir(v, o);
  // Whether a voxel may join a component, decided once (the air test reads 64 voxels).
  std::unordered_map<size_t, bool> member;
  auto joins = [&](size_t n) {
    const auto it = member.find(n);
    if (it != member.end()) return it->second;
    const bool ok = v.hu[n] > o.metalEdgeHu && inAir(toIndex(n));
    member.emplace(n, ok);
    return ok;
  };
  std::unordered_set<size_t> taken;
  std::vector<std::vector<VoxelIndex>> components;
  for (size_t start = 0; start < v.hu.size(); ++start) {
    if (v.hu[start] <= o.metalThresholdHu || taken.count(start) || !joins(start)) continue;
    std::vector<VoxelIndex> comp;
    std::vector<size_t> stack{start};
    taken.insert(start);
    while (!stack.empty()) {
      const VoxelIndex p = toIndex(stack.back());
      stack.pop_back();
      comp.push_back(p);
      for (int dk = -1; dk <= 1; ++dk)
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            const int i = p.i + di, j = p.j + dj, k = p.k + dk;
            if (i < 0 || j < 0 || k < 0 || i >= v.size[0] || j >= v.size[1] || k >= v.size[2]) continue;
            const size_t q = v.index(i, j, k);
            if (taken.count(q) || !joins(q)) continue;
            taken.insert(q);
            stack.push_back(q);
          }
    }
    components.push_back(std::move(comp));
  }
  return components;
}

struct Line {  // i = i0 + di*k, j = j0 + dj*k (index space)
  double i0 = 0, di = 0, j0 = 0, dj = 0;
  double i(double k) const { return i0 + di * k; }
  double j(double k) const { return j0 + dj * k; }
};

// Least squares of (i, j) against k; one point gives a vertical line.
Line fitLine(const std::vector<double>& ks, const std::vector<double>& is, const std::vector<double>& js) {
  const double n = static_cast<double>(ks.size());
  double sk = 0, skk = 0, si = 0, ski = 0, sj = 0, skj = 0;
  for (size_t a = 0; a < ks.size(); ++a) {
    sk += ks[a], skk += ks[a] * ks[a], si += is[a], ski += ks[a] * is[a], sj += js[a], skj += ks[a] * js[a];
  }
  Line l;
  const double den = n * skk - sk * sk;
  if (ks.size() < 2 || std::fabs(den) < 1e-12) {
    l.i0 = si / n, l.j0 = sj / n;
    return l;
  }
  l.di = (n * ski - sk * si) / den, l.i0 = (si - l.di * sk) / n;
  l.dj = (n * skj - sk * sj) / den, l.j0 = (sj - l.dj * sk) / n;
  return l;
}

// Least squares with the outliers left out: refitted without the centres more than three
// robust deviations (and 0.1 voxel) off the line, twice. A slice a streak of another metal
// part crosses near the needle is such an outlier.
Line robustLine(std::vector<double> ks, std::vector<double> is, std::vector<double> js) {
  Line l = fitLine(ks, is, js);
  for (int round = 0; round < 2 && ks.size() > 4; ++round) {
    std::vector<double> r(ks.size());
    for (size_t a = 0; a < ks.size(); ++a) r[a] = std::hypot(is[a] - l.i(ks[a]), js[a] - l.j(ks[a]));
    std::vector<double> sorted = r;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double limit = std::max(0.1, 3 * 1.4826 * sorted[sorted.size() / 2]);
    std::vector<double> k2, i2, j2;
    for (size_t a = 0; a < ks.size(); ++a)
      if (r[a] <= limit) k2.push_back(ks[a]), i2.push_back(is[a]), j2.push_back(js[a]);
    if (k2.size() == ks.size() || k2.size() < 3) break;
    ks = std::move(k2), is = std::move(i2), js = std::move(j2);
    l = fitLine(ks, is, js);
  }
  return l;
}

// A slice's ring median further than this from the needle's air level has plaster in part
// of its thickness (scanner noise moves a 64-sample median by about 10 HU).
constexpr double kAirLevelToleranceHu = 50;

// One slice's view of the needle: excess HU over the local background (the mean of a ring
// around the disc, as the disc's own background voxels are on average, clamping of the
// air's noise included) inside a disc, its centroid, the ring's median and whether the
// ring stands in air (its quartiles: robust to streak lines crossing it).
struct SliceMass {
  double mass = 0, ci = 0, cj = 0, background = 0, level = 0;
  bool inAir = false;
};

SliceMass discMass(const Volume& v, int k, double centreI, double centreJ, double radiusVox, double ringVox,
                   const MarkDetectionOptions& o) {
  SliceMass s;
  const RingStats ring = ringStats(v, k, centreI, centreJ, radiusVox + 0.5, radiusVox + ringVox, o);
  if (ring.count < 16) return s;
  s.level = ring.median;
  s.inAir = ring.plasterShare < 0.25;
  const int r = static_cast<int>(std::ceil(radiusVox + ringVox));
  const int ci = static_cast<int>(std::lround(centreI)), cj = static_cast<int>(std::lround(centreJ));
  double ringSum = 0;
  int ringCount = 0;
  for (int j = cj - r; j <= cj + r; ++j)
    for (int i = ci - r; i <= ci + r; ++i) {
      if (i < 0 || j < 0 || i >= v.size[0] || j >= v.size[1]) continue;
      const double d = std::hypot(i - centreI, j - centreJ);
      if (d <= radiusVox || d > radiusVox + ringVox) continue;
      ringSum += v.at(i, j, k), ++ringCount;
    }
  if (ringCount < 8) return s;
  s.background = ringSum / ringCount;
  double m = 0, mi = 0, mj = 0;
  for (int j = cj - r; j <= cj + r; ++j)
    for (int i = ci - r; i <= ci + r; ++i) {
      if (i < 0 || j < 0 || i >= v.size[0] || j >= v.size[1]) continue;
      if (std::hypot(i - centreI, j - centreJ) > radiusVox) continue;
      const double e = v.at(i, j, k) - s.background;
      m += e, mi += e * i, mj += e * j;
    }
  s.mass = m;
  s.ci = m > 0 ? mi / m : centreI;
  s.cj = m > 0 ? mj / m : centreJ;
  return s;
}

// The section's centre: the disc re-centred on its centroid until it settles. A needle's
// own streak lines run through its centre, so the field around it is point-symmetric
// about that centre, and a window centred there has its centroid there (a window centred
// elsewhere cuts the lines unevenly and is pulled back).
SliceMass sectionCentre(const Volume& v, int k, double centreI, double centreJ, double radiusVox, double ringVox,
                        const MarkDetectionOptions& o) {
  SliceMass m = discMass(v, k, centreI, centreJ, radiusVox, ringVox, o);
  for (int it = 0; it < 6 && m.mass > 0; ++it) {
    const double di = std::clamp(m.ci - centreI, -1.0, 1.0), dj = std::clamp(m.cj - centreJ, -1.0, 1.0);
    centreI += di, centreJ += dj;
    m = discMass(v, k, centreI, centreJ, radiusVox, ringVox, o);
    if (std::hypot(di, dj) < 1e-3) break;
  }
  return m;
}

struct CastExtent {
  int iLo = 0, iHi = -1, jLo = 0, jHi = -1;
  bool contains(double i, double j) const { return i >= iLo && i <= iHi && j >= jLo && j <= jHi; }
};

CastExtent castExtent(const Volume& v, const MarkDetectionOptions& o) {
  CastExtent e{v.size[0], -1, v.size[1], -1};
  for (int k = 0; k < v.size[2]; ++k) {
    const int16_t* s = v.slice(k);
    for (int j = 0; j < v.size[1]; ++j)
      for (int i = 0; i < v.size[0]; ++i) {
        const double h = s[static_cast<size_t>(j) * static_cast<size_t>(v.size[0]) + static_cast<size_t>(i)];
        if (h <= o.castThresholdHu || h > o.metalThresholdHu) continue;
        e.iLo = std::min(e.iLo, i), e.iHi = std::max(e.iHi, i), e.jLo = std::min(e.jLo, j), e.jHi = std::max(e.jHi, j);
      }
  }
  return e;
}

// +1 when slice index k grows towards patient superior (+z), -1 otherwise.
int superiorSign(const Volume& v, const std::string& where) {
  const double z = v.axes[2].z;
  if (std::fabs(z) < 0.5)
    throwUnsupported(where, "slices are not axial (slice direction " + fmt(v.axes[2].x, 3) + ", " + fmt(v.axes[2].y, 3) +
                                ", " + fmt(z, 3) + "): the needle marks are found in axial series only");
  return z > 0 ? 1 : -1;
}

std::string componentText(const std::vector<VoxelIndex>& c, const Volume& v) {
  int kLo = v.size[2], kHi = -1;
  double si = 0, sj = 0;
  for (const VoxelIndex& p : c) kLo = std::min(kLo, p.k), kHi = std::max(kHi, p.k), si += p.i, sj += p.j;
  const double n = static_cast<double>(c.size());
  return std::to_string(c.size()) + " voxels, slices " + std::to_string(kLo) + "-" + std::to_string(kHi) +
         " around column " + fmt(si / n, 1) + ", row " + fmt(sj / n, 1);
}

// The needle's extent along the slices and its principal axis, in mm: what tells a needle
// (long and thin) from the box's other metal (a screw, a plate).
struct MetalShape {
  int kLo = 0, kHi = -1;
  double lengthMm = 0, radiusMm = 0, tiltDeg = 0;
  double ci = 0, cj = 0, ck = 0;  // centroid, index space
  Vec3 axis{0, 0, 1};             // principal axis, unit (mm along i, j, k)
};

MetalShape metalShape(const Volume& v, const std::vector<VoxelIndex>& comp) {
  MetalShape m;
  m.kLo = v.size[2];
  const double n = static_cast<double>(comp.size());
  for (const VoxelIndex& p : comp) {
    m.kLo = std::min(m.kLo, p.k), m.kHi = std::max(m.kHi, p.k);
    m.ci += p.i / n, m.cj += p.j / n, m.ck += p.k / n;
  }
  // Covariance in mm, its principal axis by power iteration (the needle's axis).
  double c[3][3] = {};
  for (const VoxelIndex& p : comp) {
    const double d[3] = {(p.i - m.ci) * v.spacing.x, (p.j - m.cj) * v.spacing.y, (p.k - m.ck) * v.spacing.z};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) c[a][b] += d[a] * d[b] / n;
  }
  double e[3] = {0, 0, 1};
  for (int it = 0; it < 50; ++it) {
    double x[3] = {};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) x[a] += c[a][b] * e[b];
    const double len = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    if (len < 1e-12) break;
    for (int a = 0; a < 3; ++a) e[a] = x[a] / len;
  }
  double lo = 1e300, hi = -1e300;
  for (const VoxelIndex& p : comp) {
    const double t = (p.i - m.ci) * v.spacing.x * e[0] + (p.j - m.cj) * v.spacing.y * e[1] + (p.k - m.ck) * v.spacing.z * e[2];
    lo = std::min(lo, t), hi = std::max(hi, t);
  }
  // Each voxel spans about one voxel along the axis beyond its centre.
  const double along = std::fabs(e[0]) * v.spacing.x + std::fabs(e[1]) * v.spacing.y + std::fabs(e[2]) * v.spacing.z;
  m.lengthMm = hi - lo + along;
  m.radiusMm = std::sqrt(n * v.spacing.x * v.spacing.y * v.spacing.z / (std::numbers::pi * m.lengthMm));
  m.tiltDeg = std::acos(std::min(1.0, std::fabs(e[2]))) * 180 / std::numbers::pi;
  m.axis = {e[0], e[1], e[2]};
  return m;
}

// s: the direction of k towards the needle's tip (+1 or -1).
NeedleMark measureNeedle(const Volume& v, const std::vector<VoxelIndex>& comp, const CastExtent& cast, int superior, int s,
                         batch::Arch role, const std::string& where, const MarkDetectionOptions& o) {
  const std::string what = "metal component (" + componentText(comp, v) + ")";
  int kLo = v.size[2], kHi = -1;
  for (const VoxelIndex& p : comp) kLo = std::min(kLo, p.k), kHi = std::max(kHi, p.k);
  const double h = v.spacing.z, pixel = std::min(v.spacing.x, v.spacing.y);
  const double extentMm = (kHi - kLo + 1) * h;
  if (extentMm < o.minNeedleLengthMm)
    throwBadInput(where, what + " spans " + fmt(extentMm) + " mm along the slices, less than a needle's " +
                             fmt(o.minNeedleLengthMm) + " mm: not a reference mark");

  // Rough axis from the component's voxels, and the needle's radius from its median slice
  // (not its widest: a streak line's crossing may add a voxel or two to a slice).
  std::vector<double> ks, is, js;
  std::vector<size_t> counts;
  for (int k = kLo; k <= kHi; ++k) {
    double si = 0, sj = 0;
    size_t n = 0;
    for (const VoxelIndex& p : comp)
      if (p.k == k) si += p.i, sj += p.j, ++n;
    if (n == 0) continue;
    counts.push_back(n);
    ks.push_back(k), is.push_back(si / static_cast<double>(n)), js.push_back(sj / static_cast<double>(n));
  }
  std::nth_element(counts.begin(), counts.begin() + static_cast<std::ptrdiff_t>(counts.size() / 2), counts.end());
  const Line rough = fitLine(ks, is, js);
  // The disc holds the section and its partial-volume rim; no wider, since whatever else
  // it holds (a plaster face crossing the slice aslant, a crown's flank) pulls the centroid.
  const double radiusVox = std::sqrt(static_cast<double>(counts[counts.size() / 2]) / std::numbers::pi) +
                           std::max(1.5, 0.5 / pixel);
  const double ringVox = std::max(2.0, 0.8 / pixel);
  const MarkDetectionOptions& ct = o;

  // The tip is the end towards the crowns (s); it must stand in air to be measured.
  const int probe = std::max(1, static_cast<int>(std::lround(1.0 / h)));
  const int tipProbe = s > 0 ? std::max(kLo, kHi - probe) : std::min(kHi, kLo + probe);
  const double bgTip = discMass(v, tipProbe, rough.i(tipProbe), rough.j(tipProbe), radiusVox, ringVox, ct).level;
  if (bgTip >= o.castThresholdHu)
    throwBadInput(where, what + ": its end towards the crowns (slice " + std::to_string(tipProbe) + ") is in plaster (" +
                             fmt(bgTip, 0) + " HU around it): a reference needle's tip stands in air");
  const bool tipSuperior = s == superior;

  // Axis: the sections' centres in the slices standing in air whose neighbours stand in
  // air too and whose background is the needle's air level: a slice the base face or a
  // crown crosses, even in part of its thickness, has a background sloping across the
  // disc, which moves the centroid (variety 26: a face crossing 1 mm slices at a 2 degree
  // bed tilt, 0.5 mm in one slice).
  std::vector<SliceMass> sections(static_cast<size_t>(kHi - kLo + 1));
  std::vector<double> airLevels;
  for (int k = kLo; k <= kHi; ++k) {
    SliceMass& m = sections[static_cast<size_t>(k - kLo)];
    m = sectionCentre(v, k, rough.i(k), rough.j(k), radiusVox, ringVox, ct);
    if (m.inAir && m.mass > 0) airLevels.push_back(m.level);
  }
  double airLevel = 0;
  if (!airLevels.empty()) {
    std::nth_element(airLevels.begin(), airLevels.begin() + static_cast<std::ptrdiff_t>(airLevels.size() / 2), airLevels.end());
    airLevel = airLevels[airLevels.size() / 2];
  }
  auto clean = [&](int k) {
    if (k <= kLo || k >= kHi) return false;
    for (int d = -1; d <= 1; ++d)
      if (!sections[static_cast<size_t>(k + d - kLo)].inAir) return false;
    const SliceMass& m = sections[static_cast<size_t>(k - kLo)];
    return m.mass > 0 && std::fabs(m.level - airLevel) < kAirLevelToleranceHu;
  };
  std::vector<double> fk, fi, fj;
  for (int k = kLo + 1; k <= kHi - 1; ++k)
    if (clean(k)) {
      const SliceMass& m = sections[static_cast<size_t>(k - kLo)];
      fk.push_back(k), fi.push_back(m.ci), fj.push_back(m.cj);
    }
  if (fk.size() < 3) throwBadInput(where, what + ": too few slices in clear air to fit the needle's axis");
  const Line axis = robustLine(fk, fi, fj);

  // Tip along the slices: metal volume beyond a reference plane inside the air part.
  const int kEnd = s > 0 ? kHi : kLo;
  const int offset = std::max(2, static_cast<int>(std::ceil(0.8 / h)));
  const int fullCount = std::max(3, static_cast<int>(std::ceil(1.6 / h)));
  const int k0 = kEnd - s * offset;
  double full = 0;
  for (int n = 0; n < fullCount; ++n) {
    const int k = k0 - s * n;
    const SliceMass m = (k >= kLo && k <= kHi) ? discMass(v, k, axis.i(k), axis.j(k), radiusVox, ringVox, ct) : SliceMass{};
    if (!m.inAir || m.mass <= 0)
      throwBadInput(where, what + ": the needle's tip part in air is shorter than " +
                               fmt((offset + fullCount) * h, 1) + " mm (slice " + std::to_string(k) +
                               "): cannot place its tip");
    full += m.mass;
  }
  full /= fullCount;
  double beyond = 0;
  for (int n = 1; n <= offset + 3; ++n) {  // three slices past the last metal voxel: the faint partial end
    const int k = k0 + s * n;
    if (k < 0 || k >= v.size[2]) break;
    beyond += discMass(v, k, axis.i(k), axis.j(k), radiusVox, ringVox, ct).mass / full;
  }
  NeedleMark mark;
  mark.role = role;
  mark.tipTowardsSuperior = tipSuperior;
  mark.sliceIndex = k0 + s * (0.5 + beyond);
  mark.column = axis.i(mark.sliceIndex);
  mark.row = axis.j(mark.sliceIndex);
  mark.tip = v.toPatient(mark.column, mark.row, mark.sliceIndex);
  const double back = mark.sliceIndex - s;
  mark.toTip = normalized(mark.tip - v.toPatient(axis.i(back), axis.j(back), back));
  const double tiltDeg = std::acos(std::min(1.0, std::fabs(mark.toTip.z))) * 180 / std::numbers::pi;
  if (tiltDeg > o.maxNeedleTiltDeg)
    throwBadInput(where, what + ": the needle leans " + fmt(tiltDeg, 1) + " degrees from the slice normal (more than " +
                             fmt(o.maxNeedleTiltDeg, 0) + "): not an upright reference needle");
  const double farK = s > 0 ? kLo - 0.5 : kHi + 0.5;
  mark.lengthMm = norm(mark.tip - v.toPatient(axis.i(farK), axis.j(farK), farK));
  (void)cast;
  return mark;
}

// One needle may fall into pieces along its axis where it passes a crown or the base
// within the air test's ring. Pieces one after the other along the slices, each centroid
// within 1 mm (and two voxels) of the other's axis, with metal all along the axis between
// them, are one needle (two needles' tips facing each other have air between them).
std::vector<std::vector<VoxelIndex>> joinPieces(const Volume& v, std::vector<std::vector<VoxelIndex>> comps,
                                                const MarkDetectionOptions& o) {
  const double reach = std::max(1.0, 2 * std::max(v.spacing.x, v.spacing.z));
  auto offAxis = [&](const MetalShape& a, const MetalShape& b) {  // b's centroid from a's axis, mm
    const Vec3 d{(b.ci - a.ci) * v.spacing.x, (b.cj - a.cj) * v.spacing.y, (b.ck - a.ck) * v.spacing.z};
    return norm(d - a.axis * dot(d, a.axis));
  };
  for (bool joined = true; joined;) {
    joined = false;
    std::vector<MetalShape> shapes;
    for (const auto& c : comps) shapes.push_back(metalShape(v, c));
    for (size_t a = 0; a < comps.size() && !joined; ++a)
      for (size_t b = a + 1; b < comps.size() && !joined; ++b) {
        const MetalShape &sa = shapes[a], &sb = shapes[b];
        if (sa.kHi >= sb.kLo && sb.kHi >= sa.kLo) continue;  // side by side, not one after the other
        const MetalShape& longer = sa.lengthMm >= sb.lengthMm ? sa : sb;
        const MetalShape& shorter = sa.lengthMm >= sb.lengthMm ? sb : sa;
        if (longer.tiltDeg > 30 || offAxis(longer, shorter) > reach) continue;
        if (shorter.lengthMm >= 2 && offAxis(shorter, longer) > reach) continue;
        const MetalShape& low = sa.kHi < sb.kLo ? sa : sb;
        const MetalShape& high = sa.kHi < sb.kLo ? sb : sa;
        bool metal = true;
        for (int k = low.kHi + 1; k < high.kLo && metal; ++k) {
          // The longer piece's axis at slice k (index space).
          const double t = (k - longer.ck) * v.spacing.z / (std::fabs(longer.axis.z) > 1e-6 ? longer.axis.z : 1e-6);
          const int ci = static_cast<int>(std::lround(longer.ci + t * longer.axis.x / v.spacing.x));
          const int cj = static_cast<int>(std::lround(longer.cj + t * longer.axis.y / v.spacing.y));
          double peak = -1e9;
          for (int j = cj - 1; j <= cj + 1; ++j)
            for (int i = ci - 1; i <= ci + 1; ++i)
              if (i >= 0 && j >= 0 && i < v.size[0] && j < v.size[1]) peak = std::max(peak, static_cast<double>(v.at(i, j, k)));
          metal = peak > o.metalEdgeHu;
        }
        if (!metal) continue;
        comps[a].insert(comps[a].end(), comps[b].begin(), comps[b].end());
        comps.erase(comps.begin() + static_cast<std::ptrdiff_t>(b));
        joined = true;
      }
  }
  return comps;
}

const char* roleText(batch::Arch a) { return batch::archName(a); }

}  // namespace

int NeedleMark::tipSlice() const { return static_cast<int>(std::lround(sliceIndex)); }

std::vector<NeedleMark> detectReferenceMarks(const Volume& v, batch::Arch seriesRole, const std::string& where,
                                             const MarkDetectionOptions& o) {
  const int superior = superiorSign(v, where);
  std::vector<std::vector<VoxelIndex>> comps;
  for (auto& c : metalComponents(v, o))
    if (c.size() >= 3) comps.push_back(std::move(c));  // isolated hot voxels are noise, not metal objects
  comps = joinPieces(v, std::move(comps), o);
  const size_t expected = seriesRole == batch::Arch::Both ? 2 : 1;
  const std::string expectText = std::to_string(expected) + " needle mark" + (expected > 1 ? "s" : "") + " (HU > " +
                                 fmt(o.metalThresholdHu, 0) + ") in a " + roleText(seriesRole) + " series";
  const CastExtent cast = castExtent(v, o);
  // A needle is long, thin, upright and near the cast; any other metal (the box's screws
  // and plates) is listed but not taken for a mark.
  const double pixel = std::min(v.spacing.x, v.spacing.y);
  const double margin = o.maxDistanceFromCastMm / pixel;
  std::vector<const std::vector<VoxelIndex>*> needles;
  std::string others;
  for (const auto& c : comps) {
    const MetalShape m = metalShape(v, c);
    std::string why;
    if (m.lengthMm < o.minNeedleLengthMm) why = "shorter than " + fmt(o.minNeedleLengthMm, 1) + " mm";
    else if (m.lengthMm < o.minNeedleAspect * 2 * m.radiusMm) why = "not thin: " + fmt(m.lengthMm, 1) + " mm long, " + fmt(2 * m.radiusMm, 1) + " mm across";
    else if (m.tiltDeg > o.maxNeedleTiltDeg) why = "leans " + fmt(m.tiltDeg, 1) + " degrees from the slice normal";
    else if (cast.iHi < 0 || m.ci < cast.iLo - margin || m.ci > cast.iHi + margin || m.cj < cast.jLo - margin || m.cj > cast.jHi + margin)
      why = "more than " + fmt(o.maxDistanceFromCastMm, 0) + " mm from the cast";
    if (why.empty()) needles.push_back(&c);
    else others += "\n  " + componentText(c, v) + ": not a needle (" + why + ")";
  }
  if (needles.size() < expected)
    throwBadInput(where, "reference mark missing: found " + std::to_string(needles.size()) + " needle-like metal component" +
                             (needles.size() == 1 ? "" : "s") + " (at least " + fmt(o.minNeedleLengthMm, 0) +
                             " mm long, thin, within " + fmt(o.maxNeedleTiltDeg, 0) + " degrees of the slice normal, within " +
                             fmt(o.maxDistanceFromCastMm, 0) + " mm of the cast), expected " + expectText +
                             "; give the mark by hand in the batch file's <reference-marks>" + others);
  // More needle-like metal than needles (a crossing of two streak lines over plaster can
  // look like a short needle): those that give no mark (their end towards the crowns in
  // plaster, too short in air, a tip on the base's side) are no needle.
  std::optional<CastLevels> levels;
  auto measureOne = [&](const std::vector<VoxelIndex>& c) {
    if (!levels) levels = findCastLevels(v, static_cast<int>(std::ceil(o.castThresholdHu)), where.c_str());
    NeedleMark m = measureNeedle(v, c, cast, superior, levels->crownStep, seriesRole, where, o);
    // The tip lies on the occlusal plane, among the crowns: beyond the base slab on their side.
    if ((m.sliceIndex - levels->baseEdge) * levels->crownStep < 0)
      throwBadInput(where, "the needle's tip (slice " + fmt(m.sliceIndex, 1) + ") lies on the base's side of the base slab (edge slice " +
                               std::to_string(levels->baseEdge) + "), not among the crowns: cannot tell its tip; give the mark by hand");
    return m;
  };
  std::vector<NeedleMark> measured;
  if (seriesRole != batch::Arch::Both && needles.size() > expected) {
    std::vector<const std::vector<VoxelIndex>*> marking;
    for (const auto* c : needles) {
      try {
        measured.push_back(measureOne(*c));
        marking.push_back(c);
      } catch (const Error& e) {
        others += "\n  " + componentText(*c, v) + ": no mark (" + e.what() + ")";
      }
    }
    if (marking.size() == expected) return measured;
    if (!marking.empty()) needles = marking;
  }
  if (needles.size() > expected) {
    std::string list;
    for (const auto* c : needles) list += "\n  " + componentText(*c, v);
    throwBadInput(where, "found " + std::to_string(needles.size()) + " needle-like metal components, expected " + expectText +
                             ": cannot tell which is the mark; give it by hand in the batch file:" + list + others);
  }
  std::vector<NeedleMark> marks;
  if (seriesRole != batch::Arch::Both) {
    // The tip is the needle's end towards the crowns, whichever way the box lies.
    marks.push_back(measureOne(*needles[0]));
    return marks;
  }
  // Both casts in one series: the tips face each other across the gap; the higher one is
  // the maxillary's (one series cannot tell a box turned over).
  const MetalShape a = metalShape(v, *needles[0]), b = metalShape(v, *needles[1]);
  const int towardsB = b.ck > a.ck ? 1 : -1;
  NeedleMark ma = measureNeedle(v, *needles[0], cast, superior, towardsB, batch::Arch::Maxillary, where, o);
  NeedleMark mb = measureNeedle(v, *needles[1], cast, superior, -towardsB, batch::Arch::Mandible, where, o);
  if (ma.tip.z < mb.tip.z) std::swap(ma, mb), std::swap(ma.role, mb.role);
  marks.push_back(ma);
  marks.push_back(mb);
  return marks;
}

NeedleMark manualReferenceMark(const Volume& v, const batch::ReferenceMark& m, const std::string& where,
                               const MarkDetectionOptions& o) {
  const std::string what = std::string("manual ") + roleText(m.role) + " mark (slice " + std::to_string(m.slice) +
                           ", column " + fmt(m.column, 1) + ", row " + fmt(m.row, 1) + ")";
  if (m.slice < 0 || m.slice >= v.size[2] || !(m.column >= 0) || m.column > v.size[0] - 1 || !(m.row >= 0) ||
      m.row > v.size[1] - 1)
    throwBadInput(where, what + " lies outside the volume (" + std::to_string(v.size[0]) + " columns, " +
                             std::to_string(v.size[1]) + " rows, " + std::to_string(v.size[2]) + " slices)");
  const int ri = static_cast<int>(std::ceil(1.0 / v.spacing.x)), rj = static_cast<int>(std::ceil(1.0 / v.spacing.y));
  const int rk = static_cast<int>(std::ceil(1.0 / v.spacing.z));
  const int ci = static_cast<int>(std::lround(m.column)), cj = static_cast<int>(std::lround(m.row));
  bool metal = false;
  for (int k = std::max(0, m.slice - rk); k <= std::min(v.size[2] - 1, m.slice + rk) && !metal; ++k)
    for (int j = std::max(0, cj - rj); j <= std::min(v.size[1] - 1, cj + rj) && !metal; ++j)
      for (int i = std::max(0, ci - ri); i <= std::min(v.size[0] - 1, ci + ri) && !metal; ++i)
        metal = v.at(i, j, k) > o.metalThresholdHu;
  if (!metal) throwBadInput(where, what + ": no metal (HU > " + fmt(o.metalThresholdHu, 0) + ") within 1 mm of it");
  NeedleMark mark;
  mark.role = m.role;
  mark.manual = true;
  mark.column = m.column, mark.row = m.row, mark.sliceIndex = m.slice;
  mark.tip = v.toPatient(m.column, m.row, m.slice);
  return mark;
}

std::vector<NeedleMark> seriesReferenceMarks(const Volume& v, batch::Arch seriesRole, const batch::ReferenceMarks& marks,
                                             const std::string& where, const MarkDetectionOptions& o) {
  std::vector<NeedleMark> manual;
  for (const batch::ReferenceMark& m : marks.manual)
    if (m.role == seriesRole) manual.push_back(manualReferenceMark(v, m, where, o));
  const size_t expected = seriesRole == batch::Arch::Both ? 2 : 1;
  if (manual.size() > expected)
    throwBadInput(where, std::to_string(manual.size()) + " manual marks for the " + roleText(seriesRole) +
                             " series, expected " + std::to_string(expected));
  if (manual.size() == expected) {
    if (seriesRole == batch::Arch::Both) {
      // One series holds both casts: the maxillary's tip is the higher one.
      const bool firstUpper = manual[0].tip.z > manual[1].tip.z;
      manual[firstUpper ? 0 : 1].role = batch::Arch::Maxillary;
      manual[firstUpper ? 1 : 0].role = batch::Arch::Mandible;
      if (!firstUpper) std::swap(manual[0], manual[1]);
    }
    return manual;
  }
  if (!manual.empty())
    throwBadInput(where, "one manual mark given for the both-jaws series, expected two (or none, to detect them)");
  if (!marks.detect)
    throwBadInput(where, std::string("reference mark missing: detection is off and no manual mark is given for the ") +
                             roleText(seriesRole) + " series");
  return detectReferenceMarks(v, seriesRole, where, o);
}

}  // namespace divitor::ortho
