#include "core/contour/slice_contours.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "core/contour/automatic_threshold.h"
#include "core/contour/contour_crossings.h"
#include "core/contour/marching_squares.h"
#include "core/error/error.h"

namespace divitor::contour {

Layer withoutSmallContours(const Layer& layer, double minHoleArea, double minOuterArea) {
  const size_t n = layer.contours.size();
  std::vector<char> keep(n, 1);
  for (size_t i = 0; i < n; ++i) {
    const Contour& c = layer.contours[i];
    const double a = std::abs(orientedArea(c.points));
    if (a < (c.hole ? minHoleArea : minOuterArea)) keep[i] = 0;
  }
  // A contour nested in a dropped one goes with it.
  auto kept = [&](size_t i) {
    for (int p = static_cast<int>(i); p >= 0; p = layer.contours[static_cast<size_t>(p)].parent)
      if (!keep[static_cast<size_t>(p)]) return false;
    return true;
  };
  std::vector<int> newIndex(n, -1);
  Layer out;
  out.z = layer.z;
  for (size_t i = 0; i < n; ++i) {
    if (!kept(i)) continue;
    newIndex[i] = static_cast<int>(out.contours.size());
    out.contours.push_back(layer.contours[i]);
  }
  for (Contour& c : out.contours)
    if (c.parent >= 0) c.parent = newIndex[static_cast<size_t>(c.parent)];
  return out;
}

namespace {

Layer sliceLayer(const Volume& v, int k, double iso, const SliceContourOptions& o) {
  const int w = v.size[0], h = v.size[1];
  std::vector<std::vector<Vec2>> loops;
  if (o.preprocessing.isIdentity()) {
    loops = isoContours(GreyImage16{v.slice(k), w, h}, iso);
  } else {
    std::vector<float> f(v.sliceVoxels());
    const int16_t* s = v.slice(k);
    for (size_t i = 0; i < f.size(); ++i) f[i] = s[i];
    const std::vector<float> p = preprocessSlice(f.data(), w, h, o.preprocessing);
    loops = isoContours(GreyImage{p.data(), w, h}, iso);
  }
  const double sx = v.spacing.x, sy = v.spacing.y;
  for (auto& loop : loops)
    for (Vec2& p : loop) p = {p.x * sx, p.y * sy};
  // Degenerate loops (zero area) cannot bound anything.
  std::erase_if(loops, [](const std::vector<Vec2>& l) { return std::abs(orientedArea(l)) <= 0; });
  Layer layer = withoutSmallContours(layerFromLoops(std::move(loops), k * v.spacing.z), o.minHoleArea, o.minOuterArea);
  const double px = std::min(sx, sy);
  ResamplingOptions r = o.resampling;
  r.tolerance *= px;
  r.minSpacing *= px;
  r.maxSpacing *= px;
  r.curvatureWindow *= px;
  Layer dense = layer;
  for (Contour& c : layer.contours) c.points = resampleAdaptive(c.points, r);
  // Resampled contours that now cross (touching teeth) go back to their marching-squares
  // points, which never cross; repeated because restoring one can leave its partner crossing.
  for (int round = 0; round < 3; ++round) {
    const std::vector<int> crossing = crossingContours(layer, 2 * r.maxSpacing);
    if (crossing.empty()) break;
    for (const int c : crossing) layer.contours[static_cast<size_t>(c)].points = dense.contours[static_cast<size_t>(c)].points;
  }
  return layer;
}

double layerPerimeter(const Layer& layer) {
  double sum = 0;
  for (const Contour& c : layer.contours) sum += perimeter(c.points);
  return sum;
}

// The spread of the air's grey values (every 11th voxel below half-way between the lowest
// value and the iso-value): the noise a face slice's partial-volume value is lost in.
double airNoiseSigma(const Volume& v, double iso) {
  const int16_t lowest = *std::min_element(v.hu.begin(), v.hu.end());
  const double cut = (lowest + iso) / 2;
  double sum = 0, sum2 = 0;
  size_t n = 0;
  for (size_t i = 0; i < v.hu.size(); i += 11)
    if (v.hu[i] < cut) {
      sum += v.hu[i];
      sum2 += static_cast<double>(v.hu[i]) * v.hu[i];
      ++n;
    }
  if (n < 2) return 0;
  const double mean = sum / static_cast<double>(n);
  return std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mean * mean));
}

// A slice lying on a flat face (a base standing on the table, a gingival plane) holds the
// face's partial-volume value, near the iso-value, over the whole face, and its contours
// are the noise's: at the percolation threshold, one fractal cluster with hundreds of
// islands and holes, which split the surface there and cost the division search minutes.
// Such a slice (its outline longer than kFaceSliceRatio× both neighbours') is contoured
// again at an iso-value below the face's noise, which gives the face to the plaster side;
// the flat face's height comes from the grey values afterwards (surface/face_offset.h).
constexpr double kFaceSliceRatio = 2.0;
constexpr double kFaceNoiseSigmas = 6.0;

std::vector<int> recontourFaceSlices(const Volume& v, double iso, const SliceContourOptions& o, Container& container) {
  const size_t n = container.layers.size();
  std::vector<double> outline(n);
  for (size_t k = 0; k < n; ++k) outline[k] = layerPerimeter(container.layers[k]);
  std::vector<int> redone;
  double lowered = 0;
  for (size_t k = 1; k + 1 < n; ++k) {
    if (outline[k] <= kFaceSliceRatio * std::max(outline[k - 1], outline[k + 1])) continue;
    if (redone.empty()) lowered = iso - kFaceNoiseSigmas * std::max(airNoiseSigma(v, iso), 1.0);
    Layer again = sliceLayer(v, static_cast<int>(k), lowered, o);
    if (layerPerimeter(again) < outline[k]) {
      container.layers[k] = std::move(again);
      redone.push_back(static_cast<int>(k));
    }
  }
  return redone;
}

}  // namespace

SliceContours sliceContours(const Volume& v, const SliceContourOptions& o) {
  if (v.size[2] < 1 || v.hu.size() != v.voxelCount()) throwBadInput("volume", "no slices to segment");
  SliceContours out;
  if (o.thresholdHu) out.isoValue = std::ceil(*o.thresholdHu) - 0.5;
  else out.isoValue = automaticThreshold(v);
  out.container.layers.resize(static_cast<size_t>(v.size[2]));
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const unsigned threads = std::min<unsigned>(o.threads > 0 ? static_cast<unsigned>(o.threads) : hw, static_cast<unsigned>(v.size[2]));
  std::atomic<int> nextSlice{0};
  auto work = [&] {
    for (int k = nextSlice++; k < v.size[2]; k = nextSlice++)
      out.container.layers[static_cast<size_t>(k)] = sliceLayer(v, k, out.isoValue, o);
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  out.faceSlices = recontourFaceSlices(v, out.isoValue, o, out.container);
  return out;
}

}  // namespace divitor::contour
