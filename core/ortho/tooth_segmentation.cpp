#include "core/ortho/tooth_segmentation.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <thread>

#include "core/contour/automatic_threshold.h"
#include "core/error/error.h"
#include "core/geometry/plane_fit.h"
#include "core/mesh/validation.h"
#include "core/ortho/cervical_face.h"
#include "core/ortho/tooth_grid.h"
#include "core/ortho/tooth_separation.h"
#include "core/surface/volume_surface.h"

namespace divitor::ortho {

namespace {

constexpr int16_t kAirHu = -1024;
constexpr double kCervicalBand = 1.0;  // mm above the gingival face: see toothVolume
constexpr double kGumPlaneExtent = 5.0;   // mm the teeth must spread across the arch to fit its gum plane
const double kMaxTilt = 20 * std::acos(-1.0) / 180;  // a cast tilted more on the table is not a gum plane

int16_t clampedHu(double hu) {
  return static_cast<int16_t>(std::clamp(std::lround(hu), static_cast<long>(kAirHu), 3071L));
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int plasterThreshold(const Volume& volume, const TeethOptions& options) {
  if (options.thresholdHu) {
    if (!std::isfinite(*options.thresholdHu) || *options.thresholdHu < -1024 || *options.thresholdHu > 3071)
      throwBadInput("teeth", "threshold must be in [-1024, 3071] HU");
    return static_cast<int>(std::ceil(*options.thresholdHu));
  }
  return static_cast<int>(std::ceil(contour::automaticThreshold(volume, "teeth")));
}

// Air and plaster for the separating planes' cross-sections, one pair for the whole arch
// (both teeth of a contact must weigh it alike): the histogram's peaks, or without two
// peaks (a configured threshold) air and its mirror about the iso-value.
CrownGrey crownGrey(const Volume& volume, double iso) {
  try {
    const contour::HistogramPeaks peaks = contour::histogramPeaks(volume, "teeth");
    if (peaks.air < iso && iso < peaks.material) return {peaks.air, peaks.material};
  } catch (const Error&) {
  }
  return {kAirHu, 2 * iso - kAirHu};
}

// The tooth's voxels in a box one voxel larger all round, everything else air: its own
// iso-surface is then the tooth alone. Where it meets a neighbour it is cut by their
// separating plane (tooth_separation.h): the voxels of both near the plane take the grey
// value of a ramp that crosses the iso-value on the plane, so that the contours, which
// interpolate linearly between pixels, put the cut on it and not on a pixel edge. On the
// base's side the box holds one more slice: there and on the last crown slice the crown
// keeps its share of each voxel as the base beside it says (cervical_face.h), so the
// surface core's face offsets place the gingival cut where the base's face is, not on a
// slice or half a slice into the base.
Volume toothVolume(const Volume& volume, const ToothLabels& labels, size_t tooth, int crownStep, int plasterHu,
                   const std::vector<ToothSeparation>& cuts, const CervicalFace& cut) {
  const ToothRegion& r = labels.teeth[tooth];
  const uint8_t l = static_cast<uint8_t>(tooth + 1);
  const int below = crownStep > 0 ? 2 : 1, above = crownStep > 0 ? 1 : 2;
  const int i0 = r.i0 - 1, j0 = r.j0 - 1, k0 = r.firstSlice - below;
  Volume v;
  v.size = {r.i1 - r.i0 + 2, r.j1 - r.j0 + 2, r.lastSlice - r.firstSlice + 1 + below + above};
  v.spacing = volume.spacing;
  v.axes = volume.axes;
  v.origin = volume.toPatient(i0, j0, k0);
  v.hu.assign(v.voxelCount(), kAirHu);
  const double iso = plasterHu - 0.5;
  // Steep enough to reach plaster and air within a voxel and a half of the plane.
  const double slope = (iso - kAirHu) / (1.5 * std::max(volume.spacing.x, volume.spacing.y));
  // The grey value of voxel (i, j, k) labelled as on slice labelK, or air.
  const auto grey = [&](int i, int j, int k, int labelK) -> int16_t {
    const uint8_t label = labels.at(i, j, labelK);
    // Air beside the tooth keeps its grey value (a partial-volume voxel just below the
    // threshold puts the contour where it is); unclaimed plaster (the base) is air here.
    if (label == 0) return volume.at(i, j, k) < plasterHu ? volume.at(i, j, k) : kAirHu;
    bool nearOwnPlane = false;  // a neighbour's voxel the plane may give to this tooth
    double ramp = std::numeric_limits<double>::infinity();
    const Vec3 p = gridMm(volume, i, j, k);
    for (const ToothSeparation& c : cuts) {
      if (norm(p - c.point) > c.reach) continue;
      ramp = std::min(ramp, iso + slope * dot(p - c.point, c.normal));
      nearOwnPlane = nearOwnPlane || label == c.neighbour + 1;
    }
    if (label != l && !nearOwnPlane) return kAirHu;
    const double hu = std::min<double>(volume.at(i, j, k), ramp);
    return clampedHu(hu);
  };
  // Pixel (i, j) of slice k is, or is next to, another tooth's pixel.
  const auto besideNeighbour = [&](int i, int j, int k) {
    for (const auto& [di, dj] : {std::array{0, 0}, std::array{1, 0}, std::array{-1, 0}, std::array{0, 1}, std::array{0, -1}}) {
      const int ni = i + di, nj = j + dj;
      if (ni < 0 || nj < 0 || ni >= labels.columns || nj >= labels.rows) continue;
      const uint8_t n = labels.at(ni, nj, k);
      if (n != 0 && n != l) return true;
    }
    return false;
  };
  const int lastCrown = crownStep > 0 ? r.firstSlice : r.lastSlice, face = lastCrown - crownStep;
  const int cervicalSlices = static_cast<int>(std::ceil(kCervicalBand / volume.spacing.z));
  const int tip = crownStep > 0 ? r.lastSlice : r.firstSlice, beyondTip = tip + crownStep;
  const int16_t lastLevel = clampedHu(cut.crownLevel(lastCrown));
  const int16_t faceLevel = face >= 0 && face < volume.size[2] ? clampedHu(cut.crownLevel(face)) : kAirHu;
  // The ring of the box stays air, so that every contour closes inside it.
  for (int j = std::max(0, j0 + 1); j < std::min(volume.size[1], j0 + v.size[1] - 1); ++j)
    for (int i = std::max(0, i0 + 1); i < std::min(volume.size[0], i0 + v.size[0] - 1); ++i) {
      for (int k = r.firstSlice; k <= r.lastSlice; ++k) v.hu[v.index(i - i0, j - j0, k - k0)] = grey(i, j, k, k);
      // The slice beyond the tip keeps the grey values that say how far above it the
      // cusps reach (face_offset.h), below the threshold: the tip slice stays the last.
      if (beyondTip >= 0 && beyondTip < volume.size[2])
        v.hu[v.index(i - i0, j - j0, beyondTip - k0)] =
            std::min<int16_t>(grey(i, j, beyondTip, tip), static_cast<int16_t>(plasterHu - 1));
      // Next to the gum a crown voxel does not widen downwards where the base's face passes
      // through it (its plane under that pixel, cervical_face.h: the base fused to the crown
      // where the face slopes, a tilted cast), nor beside another tooth (where two crowns
      // touch down to the gum, their split wavers by a pixel from slice to slice). A free
      // flank above the face keeps whatever shape it has down to the gum: a lower incisor's
      // lingual foot, widest at the gum line, is crown.
      for (int n = cervicalSlices - 1; n >= 0; --n) {
        const int k = lastCrown + n * crownStep, upper = k + crownStep;
        if (upper < r.firstSlice || upper > r.lastSlice || (cut.baseShare(i, j, k) <= 0 && !besideNeighbour(i, j, k))) continue;
        int16_t& here = v.hu[v.index(i - i0, j - j0, k - k0)];
        here = std::min(here, v.hu[v.index(i - i0, j - j0, upper - k0)]);
      }
      // The crown cut at the base's face (cervical_face.h): on the last crown slice and the
      // face slice it keeps its share of each voxel, with the last crown slice's contour
      // (not the label's pixel outline, up to half a voxel wider).
      int16_t& last = v.hu[v.index(i - i0, j - j0, lastCrown - k0)];
      if (face >= 0 && face < volume.size[2])
        v.hu[v.index(i - i0, j - j0, face - k0)] = std::min<int16_t>(last, faceLevel);
      last = std::min<int16_t>(last, lastLevel);
    }
  return v;
}

// The direction the crowns stand in (grid frame, towards the tips): square to the plane
// through the gum line beside every tooth, so that on a cast tilted on the scanner's table
// the teeth's contact planes tilt with it; with fewer than three teeth spanning a plane,
// or an implausible one, the slice axis.
Vec3 crownAxis(const Volume& volume, const ToothLabels& labels, const std::vector<CervicalFace>& faces, int crownStep) {
  std::vector<Vec3> gum;
  for (size_t t = 0; t < labels.teeth.size(); ++t) {
    const ToothRegion& r = labels.teeth[t];
    if (r.voxels == 0) continue;
    gum.push_back(gridMm(volume, (r.i0 + r.i1 - 1) / 2.0, (r.j0 + r.j1 - 1) / 2.0, faces[t].gumSlice));
  }
  const Vec3 slices{0, 0, static_cast<double>(crownStep)};
  const auto plane = fitPlane(gum, kGumPlaneExtent);
  if (!plane || std::fabs(plane->normal.z) < std::cos(kMaxTilt)) return slices;
  return plane->normal.z * crownStep > 0 ? plane->normal : -plane->normal;
}

void meshTeeth(const Volume& volume, const ToothLabels& labels, int plasterHu, int threads, TeethResult& result) {
  const int crownStep = result.levels.crownStep;
  std::vector<size_t> found;
  for (size_t t = 0; t < labels.teeth.size(); ++t) {
    if (labels.teeth[t].voxels > 0)
      found.push_back(t);
    else
      result.missing.push_back(labels.teeth[t].fdi);
  }
  result.teeth.resize(found.size());
  result.summary.resize(found.size());
  const double iso = plasterHu - 0.5;
  // Each tooth's gum line, once: the crown axis and the tooth's own cut both read it.
  std::vector<CervicalFace> faces(labels.teeth.size());
  for (const size_t t : found) faces[t] = cervicalFace(volume, labels, labels.teeth[t], crownStep, iso);
  const auto cuts = toothSeparations(labels, volume, crownGrey(volume, iso), crownAxis(volume, labels, faces, crownStep));
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t n = next++; n < found.size(); n = next++) {
      const size_t t = found[n];
      surface::VolumeSurfaceOptions options;
      options.contours.thresholdHu = plasterHu;  // iso plasterHu − 0.5: plaster = HU >= plasterHu
      options.threads = 1;
      const ToothRegion& r = labels.teeth[t];
      ToothMesh& tooth = result.teeth[n];
      tooth.fdi = r.fdi;
      const Volume box = toothVolume(volume, labels, t, crownStep, plasterHu, cuts[t], faces[t]);
      ValidationOptions check;
      check.checkSelfIntersections = false;
      // A branching the stack surface leaves open is tried again without the stepped
      // joins, then through the intermediate-contour fallback for every branching.
      bool closed = false;
      for (int attempt = 0; attempt < 3 && !closed; ++attempt) {
        if (attempt == 1) options.surface.stepRatio = 0;
        if (attempt == 2) options.surface.forceFallback = true;
        tooth.mesh = surface::surfaceFromVolume(box, options).mesh;
        closed = validateMesh(tooth.mesh, check).closed();
      }
      ToothSummary& s = result.summary[n];
      s = {r.fdi, r.voxels, tooth.mesh.triangles.size(), closed, r.firstSlice, r.lastSlice, r.faceSlice, r.reanchored};
    }
  };
  const unsigned hardware = std::max(1u, std::thread::hardware_concurrency());
  const size_t count = std::min(found.size(), static_cast<size_t>(threads > 0 ? static_cast<unsigned>(threads) : hardware));
  std::vector<std::thread> pool;
  for (size_t w = 1; w < count; ++w) pool.emplace_back(work);
  work();
  for (std::thread& th : pool) th.join();
}

Mesh labelledModel(const std::vector<ToothMesh>& teeth) {
  Mesh model;
  for (const ToothMesh& t : teeth) {
    const uint32_t base = static_cast<uint32_t>(model.vertices.size());
    model.vertices.insert(model.vertices.end(), t.mesh.vertices.begin(), t.mesh.vertices.end());
    model.labels.insert(model.labels.end(), t.mesh.vertices.size(), t.fdi);
    for (const Triangle& tri : t.mesh.triangles) model.triangles.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
  }
  return model;
}

}  // namespace

TeethResult segmentTeeth(const Volume& volume, batch::Arch jaw, const std::vector<batch::KeyImage>& grid,
                         const TeethOptions& options) {
  if (jaw == batch::Arch::Both)
    throwUnsupported("teeth", "a series holding both arches: segment each arch's series on its own");
  if (volume.size[2] < 3 || volume.hu.size() != volume.voxelCount())
    throwBadInput("teeth", "the volume needs at least 3 slices");
  validateToothGrid(grid, volume, jaw);
  const auto t0 = std::chrono::steady_clock::now();
  TeethResult result;
  const int plasterHu = plasterThreshold(volume, options);
  result.plasterHu = plasterHu;
  result.levels = findCastLevels(volume, plasterHu, "teeth", options.levels);
  result.grid = keyImagesOf(grid, jaw);
  if (result.grid.empty()) {
    result.grid.push_back(proposeToothGrid(volume, jaw, plasterHu, result.levels, options.proposal));
    result.proposed = true;
  }
  std::set<int> keySlices;
  for (const batch::KeyImage& key : result.grid) keySlices.insert(key.slice);
  const auto cells = predictGrid(result.grid, volume.size[2]);
  if (cells.size() > 254) throwBadInput("<tooth-grid>", "more than 254 teeth");
  const ToothLabels labels = labelTeeth(volume, plasterHu, result.levels, cells, keySlices, options.labelling);
  result.labelSeconds = secondsSince(t0);
  const auto t1 = std::chrono::steady_clock::now();
  meshTeeth(volume, labels, plasterHu, options.threads, result);
  result.meshSeconds = secondsSince(t1);
  if (result.teeth.empty())
    throwBadInput(keyImageWhere(result.grid.front()), "no tooth found: no cell of the grid holds plaster of the crowns");
  result.model = labelledModel(result.teeth);
  return result;
}

Vec3 meshCentroid(const Mesh& mesh) {
  if (mesh.vertices.empty()) return {};
  const Vec3 o = mesh.vertices.front();  // tetrahedra from a near point: no cancellation far from 0
  double volume6 = 0;
  Vec3 sum{};
  for (const Triangle& t : mesh.triangles) {
    const Vec3 a = mesh.vertices[t[0]] - o, b = mesh.vertices[t[1]] - o, c = mesh.vertices[t[2]] - o;
    const double v = dot(a, cross(b, c));
    volume6 += v;
    sum += (a + b + c) * v;
  }
  if (std::abs(volume6) > 1e-9) return o + sum / (4 * volume6);
  Vec3 mean{};
  for (const Vec3& p : mesh.vertices) mean += p;
  return mean / static_cast<double>(mesh.vertices.size());
}

}  // namespace divitor::ortho
