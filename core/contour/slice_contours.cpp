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
  return out;
}

}  // namespace divitor::contour
