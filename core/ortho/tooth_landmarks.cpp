#include "core/ortho/tooth_landmarks.h"

#include <algorithm>
#include <limits>
#include <optional>

namespace divitor::ortho {

namespace {

constexpr double kSummitDepth = 0.25;   // mm below a cusp's highest point
constexpr double kContactDepth = 0.15;  // mm inside an extreme plane (contacts, buccal/lingual, cervical)
constexpr double kLowest = -std::numeric_limits<double>::max();
constexpr double kHighest = std::numeric_limits<double>::max();

int position(int fdi) { return fdi % 10; }

// Summit of a surface region: the area centroid of the surface (triangles whose corners
// all have keep[v], when given) within `depth` below its highest corner along `up`, each
// triangle clipped at that depth, set at that height (the highest vertex alone wanders over
// a flat cusp). Clipped, not only the triangles wholly inside: a summit fan's spokes reach
// deeper than the depth, and on a tilted cast the part of the surface above a plane square
// to the crown axis is a cap centred on the tip, not on the slices' summit.
// heights[v] = vertex v along up.
std::optional<Vec3> summitOf(const Mesh& mesh, Vec3 up, const std::vector<double>& heights, const std::vector<char>* keep,
                             double depth) {
  double top = kLowest;
  size_t highest = 0;
  for (size_t v = 0; v < heights.size(); ++v)
    if ((!keep || (*keep)[v]) && heights[v] > top) top = heights[v], highest = v;
  if (top == kLowest) return std::nullopt;
  const double floor = top - depth;
  Vec3 sum{};
  double area = 0;
  for (const Triangle& t : mesh.triangles) {
    if (keep && !((*keep)[t[0]] && (*keep)[t[1]] && (*keep)[t[2]])) continue;
    // The triangle's part above the floor: a polygon of up to four corners.
    Vec3 part[4];
    int n = 0;
    for (int c = 0; c < 3; ++c) {
      const uint32_t a = t[static_cast<size_t>(c)], b = t[static_cast<size_t>((c + 1) % 3)];
      const double ha = heights[a] - floor, hb = heights[b] - floor;
      if (ha >= 0) part[n++] = mesh.vertices[a];
      if ((ha >= 0) != (hb >= 0)) part[n++] = mesh.vertices[a] + (mesh.vertices[b] - mesh.vertices[a]) * (ha / (ha - hb));
    }
    for (int k = 1; k + 1 < n; ++k) {
      const double ar = 0.5 * norm(cross(part[k] - part[0], part[k + 1] - part[0]));
      sum += (part[0] + part[k] + part[k + 1]) / 3.0 * ar;
      area += ar;
    }
  }
  if (area <= 0) return mesh.vertices[highest];
  const Vec3 centroid = sum / area;
  return centroid + up * (top - dot(centroid, up));
}

// The centre of the crown's cut face: the area centroid of the triangles facing away from
// the crown (within kCervicalFacing of straight down) with every corner within
// kCervicalBand of its lowest point. On a tilted cast the cut lies on a slice, not square to
// the crown axis, and its lowest corner is up to r·sin(tilt) below the gum line at the
// tooth's centre (0.2 mm for a molar at 2°), which is where the cervical end is.
constexpr double kCervicalFacing = 0.82;  // cos 35°
constexpr double kCervicalBand = 1.5;     // mm

std::optional<Vec3> cervicalFaceCentre(const Mesh& mesh, Vec3 crown, const std::vector<double>& up, double lowest) {
  Vec3 sum{};
  double area = 0;
  for (const Triangle& t : mesh.triangles) {
    if (up[t[0]] > lowest + kCervicalBand || up[t[1]] > lowest + kCervicalBand || up[t[2]] > lowest + kCervicalBand) continue;
    const Vec3 a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const Vec3 n = cross(b - a, c - a);
    const double twice = norm(n);
    if (twice <= 0 || dot(n, crown) > -kCervicalFacing * twice) continue;
    sum += (a + b + c) / 3.0 * (0.5 * twice);
    area += 0.5 * twice;
  }
  if (area <= 0) return std::nullopt;
  return sum / area;
}

std::vector<double> heightsAlong(const Mesh& mesh, Vec3 dir) {
  std::vector<double> h(mesh.vertices.size());
  for (size_t v = 0; v < h.size(); ++v) h[v] = dot(mesh.vertices[v], dir);
  return h;
}

}  // namespace

ToothLandmarks toothLandmarks(int fdi, const Mesh& mesh, const ToothDirections& d) {
  ToothLandmarks t;
  t.fdi = fdi;
  t.directions = d;
  const std::vector<double> md = heightsAlong(mesh, d.distal), vl = heightsAlong(mesh, d.buccal),
                            up = heightsAlong(mesh, d.crown);
  const auto [mdLo, mdHi] = std::minmax_element(md.begin(), md.end());
  const auto [vlLo, vlHi] = std::minmax_element(vl.begin(), vl.end());
  const auto [upLo, upHi] = std::minmax_element(up.begin(), up.end());
  t.mesiodistalWidth = *mdHi - *mdLo;
  t.vestibulolingualWidth = *vlHi - *vlLo;
  const double cm = (*mdLo + *mdHi) / 2, cb = (*vlLo + *vlHi) / 2;
  t.centre = d.distal * cm + d.buccal * cb + d.crown * ((*upLo + *upHi) / 2);

  // The extreme vertex alone wanders over a flat or gently curved extreme: take the
  // centre of the surface just inside the extreme plane, set onto that plane.
  auto extreme = [&](Vec3 dir, const std::vector<double>& along, bool negative, double depth) {
    std::vector<double> h = along;
    if (negative)
      for (double& x : h) x = -x;
    const auto best = std::max_element(h.begin(), h.end());
    const Vec3 fallback = mesh.vertices[static_cast<size_t>(best - h.begin())];
    return summitOf(mesh, negative ? -dir : dir, h, nullptr, depth).value_or(fallback);
  };
  t.mesialContact = extreme(d.distal, md, true, kContactDepth);
  t.distalContact = extreme(d.distal, md, false, kContactDepth);
  t.lingualPoint = extreme(d.buccal, vl, true, kContactDepth);
  t.buccalPoint = extreme(d.buccal, vl, false, kContactDepth);
  t.cervicalPoint = cervicalFaceCentre(mesh, d.crown, up, *upLo).value_or(extreme(d.crown, up, true, kContactDepth));
  t.crownHeight = *upHi - dot(t.cervicalPoint, d.crown);
  t.highestPoint = extreme(d.crown, up, false, kSummitDepth);

  const int pos = position(fdi);
  t.occlusalTip = t.highestPoint;
  if (pos >= 4) {  // premolars: the buccal half; molars: its mesial quarter
    std::vector<char> part(mesh.vertices.size());
    for (size_t v = 0; v < part.size(); ++v) part[v] = vl[v] > cb && (pos <= 5 || md[v] < cm);
    const std::optional<Vec3> tip = summitOf(mesh, d.crown, up, &part, kSummitDepth);
    if (tip) t.occlusalTip = *tip;
    if (pos == 6 || pos == 7) t.cuspTip = tip;
  }
  if (pos == 3) t.cuspTip = t.highestPoint;
  return t;
}


Vec3 footprintCentre(const Mesh& mesh, const ToothDirections& d) {
  double lo[3] = {kHighest, kHighest, kHighest}, hi[3] = {kLowest, kLowest, kLowest};
  const Vec3 axes[3] = {d.distal, d.buccal, d.crown};
  for (const Vec3& p : mesh.vertices)
    for (int k = 0; k < 3; ++k) {
      const double h = dot(p, axes[k]);
      lo[k] = std::min(lo[k], h);
      hi[k] = std::max(hi[k], h);
    }
  return axes[0] * ((lo[0] + hi[0]) / 2) + axes[1] * ((lo[1] + hi[1]) / 2) + axes[2] * ((lo[2] + hi[2]) / 2);
}

}  // namespace divitor::ortho
