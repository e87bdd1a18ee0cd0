#include "core/surface/contour_stack_surface.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <thread>
#include <unordered_map>

#include "core/contour/adaptive_resampling.h"
#include "core/contour/marching_squares.h"
#include "core/contour/medial_axis.h"
#include "core/contour/polygon_overlap.h"
#include "core/error/error.h"
#include "core/mesh/self_intersections.h"
#include "core/mesh/triangle_intersection.h"
#include "core/surface/band_tiling.h"
#include "core/surface/capping.h"
#include "core/surface/complex_division.h"
#include "core/surface/layer_correspondence.h"
#include "core/surface/simple_division.h"
#include "core/surface/slab_footprint.h"

namespace divitor::surface {

using contour::Container;
using contour::Contour;
using contour::Layer;

StackSurfaceStats& StackSurfaceStats::operator+=(const StackSurfaceStats& o) {
  oneToOne += o.oneToOne;
  simpleDivisions += o.simpleDivisions;
  complexDivisions += o.complexDivisions;
  simpleMerges += o.simpleMerges;
  complexMerges += o.complexMerges;
  manyToMany += o.manyToMany;
  births += o.births;
  deaths += o.deaths;
  fallbacks += o.fallbacks;
  unresolved += o.unresolved;
  capFailures += o.capFailures;
  domeCaps += o.domeCaps;
  retiledBands += o.retiledBands;
  foldedBands += o.foldedBands;
  untangledBands += o.untangledBands;
  unboundedBands += o.unboundedBands;
  boundedSteps += o.boundedSteps;
  notes.insert(notes.end(), o.notes.begin(), o.notes.end());
  return *this;
}

std::string StackSurfaceStats::summary() const {
  return "layers " + std::to_string(layers) + ", contours " + std::to_string(contours) + ", one-to-one " +
         std::to_string(oneToOne) + ", divisions " + std::to_string(simpleDivisions) + " simple + " +
         std::to_string(complexDivisions) + " complex, merges " + std::to_string(simpleMerges) + " simple + " +
         std::to_string(complexMerges) + " complex, many-to-many " + std::to_string(manyToMany) + ", births " +
         std::to_string(births) + ", deaths " + std::to_string(deaths) + ", fallbacks " + std::to_string(fallbacks) +
         ", unresolved " + std::to_string(unresolved) + ", cap failures " + std::to_string(capFailures) +
         ", dome caps " + std::to_string(domeCaps) +
         ", re-tiled bands " + std::to_string(retiledBands) + ", untangled bands " + std::to_string(untangledBands) +
         ", folded bands " + std::to_string(foldedBands) +
         ", unbounded bands " + std::to_string(unboundedBands) + ", bounded steps " + std::to_string(boundedSteps);
}

namespace {

constexpr uint32_t kExtra = 0x80000000u;  // slab-local new vertex (chord, fallback contour)
constexpr double kFanSine = 0.02;   // least sine between a dome fan's edge and its spoke
constexpr double kMinLift = 1.0 / 8;      // of the slab, for a top cap without a face offset
using IdLoop = std::vector<uint32_t>;

struct SlabOutput {
  std::vector<Vec3> extra;
  std::vector<Triangle> triangles;
  StackSurfaceStats stats;
};

// The union of the regions bounded by `loops`, as one contour (raster at `cell`, then
// sub-pixel marching squares on the mask): the fallback's intermediate contour. dilate:
// cells the mask is grown by first (a square of 2·dilate + 1), so every loop lies strictly
// inside the contour.
std::optional<std::vector<Vec2>> unionContour(const std::vector<const std::vector<Vec2>*>& loops, double cell, int dilate = 0) {
  contour::Box2 box;
  for (const auto* l : loops)
    for (const Vec2 p : *l) box.add(p);
  const Vec2 origin = box.lo - Vec2{(2 + dilate) * cell, (2 + dilate) * cell};
  const int w = static_cast<int>(std::ceil((box.hi.x - box.lo.x) / cell)) + 5 + 2 * dilate;
  const int h = static_cast<int>(std::ceil((box.hi.y - box.lo.y) / cell)) + 5 + 2 * dilate;
  if (static_cast<double>(w) * h > 4e7) return std::nullopt;
  std::vector<float> mask(static_cast<size_t>(w) * static_cast<size_t>(h), 0.0f);
  for (const auto* l : loops) {
    for (int y = 0; y < h; ++y) {
      const double py = origin.y + y * cell;
      std::vector<double> xs;
      const size_t n = l->size();
      for (size_t i = 0; i < n; ++i) {
        const Vec2 a = (*l)[i], b = (*l)[(i + 1) % n];
        if ((a.y > py) != (b.y > py)) xs.push_back(a.x + (py - a.y) * (b.x - a.x) / (b.y - a.y));
      }
      std::sort(xs.begin(), xs.end());
      for (size_t k = 0; k + 1 < xs.size(); k += 2) {
        const int x0 = std::max(0, static_cast<int>(std::ceil((xs[k] - origin.x) / cell)));
        const int x1 = std::min(w - 1, static_cast<int>(std::floor((xs[k + 1] - origin.x) / cell)));
        for (int x = x0; x <= x1; ++x) mask[static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)] = 1.0f;
      }
    }
  }
  for (int pass = 0; pass < dilate; ++pass) {
    const std::vector<float> before = mask;
    const auto at = [&](int x, int y) { return before[static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)]; };
    for (int y = 1; y + 1 < h; ++y)
      for (int x = 1; x + 1 < w; ++x)
        if (at(x, y) == 0.0f && (at(x - 1, y) + at(x + 1, y) + at(x, y - 1) + at(x, y + 1) + at(x - 1, y - 1) + at(x + 1, y - 1) +
                                 at(x - 1, y + 1) + at(x + 1, y + 1)) > 0.0f)
          mask[static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)] = 1.0f;
  }
  std::vector<std::vector<Vec2>> found = contour::isoContours(contour::GreyImage{mask.data(), w, h}, 0.5);
  std::optional<std::vector<Vec2>> outer;
  for (auto& f : found) {
    if (contour::orientedArea(f) <= 0) continue;  // holes of the union are not needed
    if (outer) return std::nullopt;                // the union is not one piece at this resolution
    for (Vec2& p : f) p = origin + p * cell;
    outer = std::move(f);
  }
  if (!outer) return std::nullopt;
  contour::ResamplingOptions r{0.3 * cell, cell, 4 * cell, 1.5 * cell, 6};
  return contour::resampleAdaptive(*outer, r);
}

class SlabBuilder {
 public:
  SlabBuilder(const Layer& lower, const std::vector<IdLoop>& lowerIds, const Layer& upper,
              const std::vector<IdLoop>& upperIds, const StackSurfaceOptions& options)
      : lo_(lower), hi_(upper), loIds_(lowerIds), hiIds_(upperIds), o_(options) {}

  SlabOutput build() {
    const double line = o_.division.lineSpacing;
    std::vector<Overlap> overlaps = contourOverlaps(lo_, hi_, line);
    // A hole follows a hole only inside material that continues: their parents overlap.
    std::set<std::pair<int, int>> pairs;
    for (const auto& ov : overlaps) pairs.insert({ov.lower, ov.upper});
    std::erase_if(overlaps, [&](const Overlap& ov) {
      const Contour& a = lo_.contours[static_cast<size_t>(ov.lower)];
      const Contour& b = hi_.contours[static_cast<size_t>(ov.upper)];
      return a.hole && !pairs.count({a.parent, b.parent});
    });
    for (const auto& ov : overlaps) pairs_.push_back({ov.lower, ov.upper});
    const std::vector<LayerEvent> events = classifyEvents(lo_, hi_, overlaps);
    for (const auto& e : events)
      if (e.kind == EventKind::Birth) born_.insert(e.upper[0]);
      else if (e.kind == EventKind::Death) dead_.insert(e.lower[0]);
    // Caps last: a cap lifted off its layer is checked against the slab's bands (cap()).
    for (const auto& e : events)
      if (e.kind != EventKind::Birth && e.kind != EventKind::Death) handle(e);
    relieveLeaningBands();
    for (const auto& e : events)
      if (e.kind == EventKind::Birth || e.kind == EventKind::Death) handle(e);
    out_.stats.unboundedBands = unbounded_;
    return std::move(out_);
  }

 private:
  uint32_t addExtra(Vec2 p, double z) {
    out_.extra.push_back({p.x, p.y, z});
    return kExtra | static_cast<uint32_t>(out_.extra.size() - 1);
  }

  // A band, or where one loop lies well inside the other (a tooth meeting the base, a
  // step), a vertical wall under the small loop and a flat ring on the big loop's layer:
  // a ruled band there would lean across the whole ring (the "sheets" of naive tilings).
  enum class Step { None, MidHeight, OnBigLayer };
  // bigZ: the height of the big loop's ring for OnBigLayer when it was raised off its layer.
  void band(const std::vector<Vec2>& p, const IdLoop& pid, const std::vector<Vec2>& q, const IdLoop& qid,
            Step mode = Step::MidHeight, std::optional<double> bigZ = std::nullopt) {
    stepped_ = true;
    if (mode != Step::None) {
      if (stepsInto(p, q)) return step(p, pid, q, qid, true, mode == Step::MidHeight, bigZ);
      if (stepsInto(q, p)) return step(q, qid, p, pid, false, mode == Step::MidHeight, bigZ);
    }
    stepped_ = false;
    ruledBand(p, pid, q, qid);
  }

  bool stepsInto(const std::vector<Vec2>& big, const std::vector<Vec2>& small) const {
    return (anyStep_ || (o_.stepRatio > 0 && std::abs(contour::orientedArea(big)) > o_.stepRatio * std::abs(contour::orientedArea(small)))) &&
           strictlyInside(small, big);
  }

  // The face beyond the layer at z towards `direction`; offset 0 without an estimator.
  FaceEstimate faceOf(const contour::Region& region, double z, int direction) const {
    return o_.faceOffset ? o_.faceOffset(region, z, direction) : FaceEstimate{};
  }
  double offsetOf(const contour::Region& region, double z, int direction) const { return faceOf(region, z, direction).offset; }

  IdLoop copyAt(const std::vector<Vec2>& loop, double z) {
    IdLoop ids;
    for (const Vec2 v : loop) ids.push_back(addExtra(v, z));
    return ids;
  }

  static bool strictlyInside(const std::vector<Vec2>& small, const std::vector<Vec2>& big) {
    const contour::Box2 bs = contour::boundsOf(small), bb = contour::boundsOf(big);
    if (bs.lo.x <= bb.lo.x || bs.lo.y <= bb.lo.y || bs.hi.x >= bb.hi.x || bs.hi.y >= bb.hi.y) return false;
    for (const Vec2 v : small)
      if (!contour::insideLoop(big, v)) return false;
    for (const Vec2 v : big)
      if (contour::insideLoop(small, v)) return false;
    return true;
  }

  // big on its own layer, small on the other; bigBelow: big is the lower loop. At
  // mid-height the enclosed volume is the trapezoid of the two areas; the parts of a
  // division step on the father's layer instead, where the rings of the parts meet along
  // their shared chord (walls up to mid-height there would coincide).
  void step(const std::vector<Vec2>& big, const IdLoop& bigIds, const std::vector<Vec2>& small, const IdLoop& smallIds,
            bool bigBelow, bool midHeight, std::optional<double> bigZ) {
    if (!midHeight) return stepOnBigLayer(big, bigIds, small, smallIds, bigBelow, bigZ.value_or(bigBelow ? lo_.z : hi_.z));
    // The ring where the volume puts the face (the columns inside big that end between
    // the layers), else at mid-height.
    const double h = offsetOf({&big}, bigBelow ? lo_.z : hi_.z, bigBelow ? 1 : -1);
    const double zm = h > 0 ? (bigBelow ? lo_.z + h : hi_.z - h) : 0.5 * (lo_.z + hi_.z);
    const size_t trianglesBefore = out_.triangles.size(), extraBefore = out_.extra.size();
    IdLoop foot, rim;
    for (const Vec2 v : small) foot.push_back(addExtra(v, zm));
    for (const Vec2 v : big) rim.push_back(addExtra(v, zm));
    try {
      const auto ring = capTriangles({{&big, &rim}, {&small, &foot}}, bigBelow);
      out_.triangles.insert(out_.triangles.end(), ring.begin(), ring.end());
    } catch (const Error&) {
      undoStep(trianglesBefore, extraBefore, big, bigIds, small, smallIds, bigBelow);
      return;
    }
    if (bigBelow) {
      ruledBand(big, bigIds, big, rim);
      ruledBand(small, foot, small, smallIds);
    } else {
      ruledBand(small, smallIds, small, foot);
      ruledBand(big, rim, big, bigIds);
    }
  }

  void stepOnBigLayer(const std::vector<Vec2>& big, const IdLoop& bigIds, const std::vector<Vec2>& small,
                      const IdLoop& smallIds, bool bigBelow, double z) {
    const size_t trianglesBefore = out_.triangles.size(), extraBefore = out_.extra.size();
    IdLoop foot;
    for (const Vec2 v : small) foot.push_back(addExtra(v, z));
    try {
      const auto ring = capTriangles({{&big, &bigIds}, {&small, &foot}}, bigBelow);
      out_.triangles.insert(out_.triangles.end(), ring.begin(), ring.end());
    } catch (const Error&) {
      undoStep(trianglesBefore, extraBefore, big, bigIds, small, smallIds, bigBelow);
      return;
    }
    if (bigBelow) ruledBand(small, foot, small, smallIds);
    else ruledBand(small, smallIds, small, foot);
  }

  // A step whose ring the cap triangulation refused: drops what it added and joins the
  // loops by a ruled band instead.
  void undoStep(size_t trianglesBefore, size_t extraBefore, const std::vector<Vec2>& big, const IdLoop& bigIds,
                const std::vector<Vec2>& small, const IdLoop& smallIds, bool bigBelow) {
    out_.triangles.resize(trianglesBefore);
    out_.extra.resize(extraBefore);
    stepped_ = false;
    if (bigBelow) ruledBand(big, bigIds, small, smallIds);
    else ruledBand(small, smallIds, big, bigIds);
  }

  // A band that leaves the slab's footprint (slab_footprint.h: it lags across a gap, or
  // through the material) is tiled by minimal area where that one stays inside; else it is
  // kept and counted, and the event tries a bounded construction (handle, branching).
  // Walls (a loop and its copy) lie on their loop.
  void ruledBand(const std::vector<Vec2>& p, const IdLoop& pid, const std::vector<Vec2>& q, const IdLoop& qid) {
    const int m = static_cast<int>(p.size());
    BandFold fold = BandFold::None;
    std::vector<BandTriangle> band = tileBand(p, q, hi_.z - lo_.z, &fold);
    if (&p != &q && !bounded(p, q, band)) {
      bool folds = false;
      std::vector<BandTriangle> minimal = tileMinimalArea(p, q, &folds);
      if (!folds && bounded(p, q, minimal)) {
        band = std::move(minimal);
        ++out_.stats.retiledBands;
      } else {
        ++unbounded_;
      }
    }
    if (fold == BandFold::Retiled) ++out_.stats.retiledBands;
    if (fold == BandFold::Untangled) ++out_.stats.untangledBands;
    if (fold == BandFold::Kept) ++out_.stats.foldedBands;
    for (const auto& t : band) {
      Triangle tri;
      for (int k = 0; k < 3; ++k)
        tri[static_cast<size_t>(k)] = t[static_cast<size_t>(k)] < m ? pid[static_cast<size_t>(t[static_cast<size_t>(k)])]
                                                                     : qid[static_cast<size_t>(t[static_cast<size_t>(k)] - m)];
      out_.triangles.push_back(tri);
    }
  }

  // Every triangle of the band lies in the slab's footprint. A triangle whose corner lies
  // within a cell of the opposite edge is within a cell of that edge, which is on a contour
  // (or a chord, or the intermediate contour, inside the footprint too): not tested, so the
  // footprint is only rasterised for slabs with leaning bands.
  bool bounded(const std::vector<Vec2>& p, const std::vector<Vec2>& q, const std::vector<BandTriangle>& band) {
    if (lo_.contours.empty() || hi_.contours.empty()) return true;
    const double cell = o_.division.chordSpacing;
    const int m = static_cast<int>(p.size());
    auto at = [&](int i) { return i < m ? p[static_cast<size_t>(i)] : q[static_cast<size_t>(i - m)]; };
    for (const auto& t : band) {
      const Vec2 a = at(t[0]), b = at(t[1]), c = at(t[2]);
      // The band's edge on a loop is (a, b) for a p-step, (a, b) for a q-step too (band.h).
      const Vec2 e = b - a;
      const double len = norm(e);
      const double near = 0.7 * cell * len;  // within a cell of the edge: in its cells or their neighbours
      if (len > 0 && std::abs(cross(e, c - a)) <= near && dot(c - a, e) >= -near && dot(c - b, e) <= near) continue;
      if (!footprint_) footprint_.emplace(lo_, hi_, cell);
      if (!footprint_->covers(a, b, c)) return false;
    }
    return true;
  }

  static std::vector<const std::vector<Vec2>*> holesOf(const Layer& layer, int index) {
    std::vector<const std::vector<Vec2>*> out;
    for (const int c : contour::childrenOf(layer, index)) out.push_back(&layer.contours[static_cast<size_t>(c)].points);
    return out;
  }

  static contour::Region regionOf(const Layer& layer, int index) {
    contour::Region r{&layer.contours[static_cast<size_t>(index)].points};
    for (const auto* h : holesOf(layer, index)) r.push_back(h);
    return r;
  }

  struct Ring {
    std::vector<Vec2> points;
    IdLoop ids;
  };

  // Cuts the father ring into one part per child (in the order of `children`).
  std::optional<std::vector<Ring>> divideInto(const std::vector<Vec2>& father, const IdLoop& fatherIds, double fatherZ,
                                              const std::vector<const std::vector<Vec2>*>& obstacles, const Layer& childLayer,
                                              const std::vector<int>& children) {
    std::vector<contour::Region> regions;
    for (const int c : children) regions.push_back(regionOf(childLayer, c));
    std::optional<Division> d;
    if (children.size() == 2) d = simpleDivision(father, obstacles, regions, o_.division);
    if (!d) d = complexDivision(father, obstacles, regions, o_.division);
    if (!d) return std::nullopt;
    std::vector<uint32_t> ids(d->points.size());
    for (size_t i = 0; i < d->points.size(); ++i) ids[i] = i < father.size() ? fatherIds[i] : addExtra(d->points[i], fatherZ);
    std::vector<Ring> rings(children.size());
    for (size_t k = 0; k < d->parts.size(); ++k) {
      Ring& r = rings[static_cast<size_t>(d->childOfPart[k])];
      r.points = pointsOf(d->parts[k], d->points);
      for (const int i : d->parts[k]) r.ids.push_back(ids[static_cast<size_t>(i)]);
    }
    return rings;
  }

  // Cuts the father ring into one part per child and bands each part to its child.
  bool divide(const std::vector<Vec2>& father, const IdLoop& fatherIds, double fatherZ,
              const std::vector<const std::vector<Vec2>*>& obstacles, const Layer& childLayer,
              const std::vector<IdLoop>& childIds, const std::vector<int>& children, bool fatherBelow) {
    const size_t extraBefore = out_.extra.size();
    partStarts_.clear();
    auto rings = divideInto(father, fatherIds, fatherZ, obstacles, childLayer, children);
    if (!rings) return false;
    auto childPoints = [&](size_t k) -> const std::vector<Vec2>& {
      return childLayer.contours[static_cast<size_t>(children[k])].points;
    };
    // A part steps onto its child (teeth standing on the base or on a ridge): the rings are
    // one flat face, raised with the whole father to where the volume puts it, and the
    // parts that do not step (a crown nearly as wide as its part of a narrow ridge) are
    // banded from there, not from a ring up to a slice off the face. The division is redone
    // on the raised copy (the same cut in the plane).
    std::optional<double> ringZ;
    bool someStep = false;
    for (size_t k = 0; o_.faceOffset && obstacles.empty() && !someStep && k < children.size(); ++k)
      someStep = stepsInto((*rings)[k].points, childPoints(k));
    if (someStep) {
      const int direction = fatherBelow ? 1 : -1;
      if (const double h = offsetOf({&father}, fatherZ, direction); h > 0) {
        out_.extra.resize(extraBefore);
        ringZ = fatherZ + direction * h;
        const IdLoop raised = copyAt(father, *ringZ);
        rings = divideInto(father, raised, *ringZ, obstacles, childLayer, children);
        if (!rings) return false;
        partStarts_.push_back(out_.triangles.size());
        if (fatherBelow) ruledBand(father, fatherIds, father, raised);
        else ruledBand(father, raised, father, fatherIds);
      }
    }
    allPartsStep_ = true;
    for (size_t k = 0; k < children.size(); ++k) {
      partStarts_.push_back(out_.triangles.size());
      const Ring& part = (*rings)[k];
      const int child = children[k];
      const auto& cp = childPoints(k);
      const auto& cid = childIds[static_cast<size_t>(child)];
      const size_t from = out_.triangles.size();
      if (fatherBelow) band(part.points, part.ids, cp, cid, Step::OnBigLayer, ringZ);
      else band(cp, cid, part.points, part.ids, Step::OnBigLayer, ringZ);
      allPartsStep_ = allPartsStep_ && stepped_;
      if (!stepped_) {
        const Ring& kept = partRings_.emplace_back(part);
        if (fatherBelow) plainBands_.push_back({from, out_.triangles.size(), &kept.points, &kept.ids, &cp, &cid, false});
        else plainBands_.push_back({from, out_.triangles.size(), &cp, &cid, &kept.points, &kept.ids, false});
      }
    }
    return true;
  }

  // M → N: every contour is divided among the contours it overlaps on the other layer,
  // and each overlapping pair is banded part to part. The chords stay shared inside each
  // contour, so the surface is closed whatever the overlap graph.
  bool pairwiseParts(const LayerEvent& e) {
    const size_t extraBefore = out_.extra.size(), trianglesBefore = out_.triangles.size();
    auto partsOf = [&](const Layer& layer, const std::vector<IdLoop>& ids, int c, const Layer& other,
                       const std::vector<int>& partners) -> std::optional<std::vector<Ring>> {
      const auto& pts = layer.contours[static_cast<size_t>(c)].points;
      if (partners.size() == 1) return std::vector<Ring>{{pts, ids[static_cast<size_t>(c)]}};
      return divideInto(pts, ids[static_cast<size_t>(c)], layer.z, holesOf(layer, c), other, partners);
    };
    std::map<std::pair<int, int>, std::pair<Ring, Ring>> bands;
    bool ok = true;
    for (const int a : e.lower) {
      std::vector<int> partners;
      for (const auto& [lo, hi] : pairs_)
        if (lo == a && std::find(e.upper.begin(), e.upper.end(), hi) != e.upper.end()) partners.push_back(hi);
      const auto rings = partsOf(lo_, loIds_, a, hi_, partners);
      if (!rings) { ok = false; break; }
      for (size_t k = 0; k < partners.size(); ++k) bands[{a, partners[k]}].first = (*rings)[k];
    }
    for (size_t u = 0; ok && u < e.upper.size(); ++u) {
      const int b = e.upper[u];
      std::vector<int> partners;
      for (const auto& [lo, hi] : pairs_)
        if (hi == b && std::find(e.lower.begin(), e.lower.end(), lo) != e.lower.end()) partners.push_back(lo);
      const auto rings = partsOf(hi_, hiIds_, b, lo_, partners);
      if (!rings) { ok = false; break; }
      for (size_t k = 0; k < partners.size(); ++k) bands[{partners[k], b}].second = (*rings)[k];
    }
    if (!ok) {
      out_.extra.resize(extraBefore);
      out_.triangles.resize(trianglesBefore);
      return false;
    }
    for (const auto& [key, rings] : bands) band(rings.first.points, rings.first.ids, rings.second.points, rings.second.ids, Step::None);
    return true;
  }

  // A cap closes material below it (top) or above it; with a face estimator it is
  // lifted off the layer to where the material really ends, joined by a vertical wall,
  // or, over a dome, rises to its summit (domeCap). lift: the fraction of the face offset
  // the cap is lifted by.
  void cap(const Layer& layer, const std::vector<IdLoop>& ids, int index, bool top, bool withHoles, double lift = 1.0) {
    std::vector<int> members{index};
    if (withHoles)
      for (const int c : contour::childrenOf(layer, index)) members.push_back(c);
    contour::Region region;
    for (const int m : members) region.push_back(&layer.contours[static_cast<size_t>(m)].points);
    const size_t extraBefore = out_.extra.size(), trianglesBefore = out_.triangles.size();
    const FaceEstimate face = faceOf(region, layer.z, top ? 1 : -1);
    if (lift == 1.0 && members.size() == 1 && domeCap(*region[0], ids[static_cast<size_t>(index)], layer.z, top, face)) {
      if (!meetsEarlier(trianglesBefore)) return;
      // A band leans over the summit fan: undo it, the flat cap is lowered as far as needed.
      out_.triangles.resize(trianglesBefore);
      out_.extra.resize(extraBefore);
      --out_.stats.domeCaps;
    }
    // Without a face offset a top cap inside the stack is still lifted a little: a loop that
    // lives in one layer only (a pit under a tilted face) may have its bottom cap on the layer.
    const double offset = face.offset;
    const double h = lift * (offset > 0 || !top ? offset : kMinLift * (hi_.z - lo_.z));
    std::vector<IdLoop> lifted;
    for (const int m : members)
      lifted.push_back(h > 0 ? copyAt(layer.contours[static_cast<size_t>(m)].points, layer.z + (top ? h : -h))
                             : ids[static_cast<size_t>(m)]);
    std::vector<CapLoop> loops;
    for (size_t k = 0; k < members.size(); ++k) loops.push_back({region[k], &lifted[k]});
    try {
      const auto tris = capTriangles(loops, top);
      out_.triangles.insert(out_.triangles.end(), tris.begin(), tris.end());
    } catch (const Error&) {
      out_.extra.resize(extraBefore);
      ++out_.stats.capFailures;
      return;
    }
    if (h > 0) {
      for (size_t k = 0; k < members.size(); ++k) wall(*region[k], ids[static_cast<size_t>(members[k])], lifted[k], top);
      // A band of the slab may lean over the lifted cap (a pit in the base closing under a
      // tilted face while the outer contour moves across it): the face is lowered towards
      // the layer until it clears the band, but not onto it (where the other slab's cap of
      // a one-slice pit would lie too).
      if (lift > 1.0 / 16 && meetsEarlier(trianglesBefore)) {
        out_.triangles.resize(trianglesBefore);
        out_.extra.resize(extraBefore);
        cap(layer, ids, index, top, withHoles, lift / 2);
      }
    }
  }

  // A cusp's tip ends in a point between the layers, which a flat cap at the mean height
  // cuts off by up to half a slice. Where the face has a summit (face_offset.h) well
  // inside the loop (not at its rim, as on a sloping plateau), the cap is a
  // fan from the loop to the summit, on a wall as high as keeps the mean height: a cone
  // of rim height r and apex a has mean r + (a − r)/3. Only for a loop star-shaped from
  // the summit, so the fan cannot fold. False: cap it flat.
  bool domeCap(const std::vector<Vec2>& loop, const IdLoop& ids, double z, bool top, const FaceEstimate& face) {
    if (!face.summit || contour::orientedArea(loop) <= 0) return false;
    const double apex = face.summitOffset;
    const double rim = std::clamp((3 * face.offset - apex) / 2, 0.0, face.offset);
    const Vec2 s = *face.summit;
    double perimeter = 0;
    const size_t n = loop.size();
    for (size_t i = 0; i < n; ++i) {
      const Vec2 a = loop[i], b = loop[(i + 1) % n], e = b - a;
      const double len = norm(e);
      // Star-shaped: the summit strictly left of every edge, at a clear angle.
      if (cross(e, s - a) < kFanSine * len * norm(s - a)) return false;
      perimeter += len;
    }
    // Central: at least half the loop's mean inner radius (2·area / perimeter) from its rim.
    if (contour::distanceToLoops({loop}, s) < contour::orientedArea(loop) / perimeter) return false;
    const bool onWall = rim > 0.1 * apex;  // else the wall's faces would be slivers
    const IdLoop ring = onWall ? copyAt(loop, z + (top ? rim : -rim)) : ids;
    const uint32_t tip = addExtra(s, z + (top ? apex : -apex));
    for (size_t i = 0; i < n; ++i) {
      const uint32_t a = ring[i], b = ring[(i + 1) % n];
      out_.triangles.push_back(top ? Triangle{a, b, tip} : Triangle{b, a, tip});
    }
    if (onWall) wall(loop, ids, ring, top);
    ++out_.stats.domeCaps;
    return true;
  }

  Vec3 position(uint32_t id) {
    if (id & kExtra) return out_.extra[id & ~kExtra];
    if (positions_.empty())
      for (const auto& side : {std::pair{&lo_, &loIds_}, std::pair{&hi_, &hiIds_}})
        for (size_t c = 0; c < side.second->size(); ++c)
          for (size_t k = 0; k < (*side.second)[c].size(); ++k) {
            const Vec2 p = side.first->contours[c].points[k];
            positions_[(*side.second)[c][k]] = {p.x, p.y, side.first->z};
          }
    return positions_.at(id);
  }

  // A triangle's bounding box (slab positions); two boxes that cannot touch.
  using Box = std::pair<Vec3, Vec3>;
  Box boxOf(const Triangle& t) {
    Box b{position(t[0]), position(t[0])};
    for (const uint32_t v : t) {
      const Vec3 p = position(v);
      b.first = {std::min(b.first.x, p.x), std::min(b.first.y, p.y), std::min(b.first.z, p.z)};
      b.second = {std::max(b.second.x, p.x), std::max(b.second.y, p.y), std::max(b.second.z, p.z)};
    }
    return b;
  }
  static bool apart(const Box& a, const Box& b) {
    return a.second.x < b.first.x || b.second.x < a.first.x || a.second.y < b.first.y || b.second.y < a.first.y ||
           a.second.z < b.first.z || b.second.z < a.first.z;
  }

  // The triangles added since `from` (a cap and its walls) meet an earlier one of the slab,
  // pair by pair against the few near them: cheaper than a local mesh for every cap.
  bool meetsEarlier(size_t from) { return rangeMeetsOthers(from, out_.triangles.size(), false); }

  // The slab's triangles in groups starting at `starts` (the last one runs to the end) meet
  // one another across groups (other than along shared edges and corners,
  // self_intersections.h): a local mesh, one group per part.
  bool meets(const std::vector<size_t>& starts) {
    Mesh local;
    std::vector<uint32_t> groups;
    std::unordered_map<uint32_t, uint32_t> index;
    auto add = [&](const Triangle& t, uint32_t group) {
      Triangle l;
      for (size_t k = 0; k < 3; ++k) {
        const auto [it, fresh] = index.try_emplace(t[k], static_cast<uint32_t>(local.vertices.size()));
        if (fresh) local.vertices.push_back(position(t[k]));
        l[k] = it->second;
      }
      local.triangles.push_back(l);
      groups.push_back(group);
    };
    // Among themselves, the flat faces at one height (the parts' rings on the father's
    // layer) are triangulations of disjoint parts: one group, kept out of the exact
    // coplanar tests along every chord.
    std::map<double, uint32_t> flatGroup;
    uint32_t group = 0;
    for (size_t t = starts[0]; t < out_.triangles.size(); ++t) {
      while (group < starts.size() && starts[group] <= t) ++group;
      const Triangle& tri = out_.triangles[t];
      const double z = position(tri[0]).z;
      const bool flat = position(tri[1]).z == z && position(tri[2]).z == z;
      add(tri, flat ? flatGroup.try_emplace(z, static_cast<uint32_t>(starts.size() + 1 + flatGroup.size())).first->second : group);
    }
    return !findSelfIntersections(local, 1, &groups).pairs.empty();
  }

  // The fallback: the union of the event's regions as an intermediate contour at mid-height.
  bool intermediateContour(const LayerEvent& e) {
    std::vector<const std::vector<Vec2>*> loops;
    for (const int a : e.lower) loops.push_back(&lo_.contours[static_cast<size_t>(a)].points);
    for (const int b : e.upper) loops.push_back(&hi_.contours[static_cast<size_t>(b)].points);
    const bool hole = lo_.contours[static_cast<size_t>(e.lower[0])].hole;
    std::optional<std::vector<Vec2>> u = unionContour(loops, o_.division.chordSpacing / 2);
    if (!u) return false;
    if ((contour::orientedArea(*u) > 0) == hole) std::reverse(u->begin(), u->end());
    const size_t extraBefore = out_.extra.size(), trianglesBefore = out_.triangles.size(), bandsBefore = plainBands_.size();
    const double zm = 0.5 * (lo_.z + hi_.z);
    IdLoop uid;
    for (const Vec2 p : *u) uid.push_back(addExtra(p, zm));
    const auto& a0 = lo_.contours[static_cast<size_t>(e.lower[0])];
    const auto& b0 = hi_.contours[static_cast<size_t>(e.upper[0])];
    bool ok = true;
    std::vector<size_t> starts{trianglesBefore};  // the lower side's band or parts, then the upper's
    if (e.lower.size() == 1) band(a0.points, loIds_[static_cast<size_t>(e.lower[0])], *u, uid);
    else ok = divide(*u, uid, zm, {}, lo_, loIds_, e.lower, false);
    if (e.lower.size() > 1) starts.insert(starts.end(), partStarts_.begin(), partStarts_.end());
    starts.push_back(out_.triangles.size());
    if (ok && e.upper.size() == 1) band(*u, uid, b0.points, hiIds_[static_cast<size_t>(e.upper[0])]);
    else if (ok) ok = divide(*u, uid, zm, {}, hi_, hiIds_, e.upper, true);
    if (ok && e.upper.size() > 1) starts.insert(starts.end(), partStarts_.begin(), partStarts_.end());
    fallbackStarts_ = std::move(starts);
    if (!ok) {
      out_.extra.resize(extraBefore);
      out_.triangles.resize(trianglesBefore);
      plainBands_.resize(bandsBefore);
    }
    return ok;
  }

  // A fallback for a division or merge whose children lie strictly inside the father (the
  // cusps of one crown parting within a slice, one bulging past every straight chord):
  // vertical walls under the father and the children and a flat ring between them, where
  // the volume puts the face (else at mid-height). It cannot cross itself, whatever the
  // shapes. Children and father without holes only.
  // outer: a loop strictly holding the father and the children (the dilated intermediate
  // contour) that takes the father's place in the ring, joined to the father by a band.
  bool ringApplies(const LayerEvent& e, const std::vector<Vec2>* outer = nullptr) const {
    const bool fatherBelow = e.lower.size() == 1;
    const Layer& fl = fatherBelow ? lo_ : hi_;
    const Layer& cl = fatherBelow ? hi_ : lo_;
    const int f = fatherBelow ? e.lower[0] : e.upper[0];
    const auto& father = fl.contours[static_cast<size_t>(f)];
    if (father.hole || !contour::childrenOf(fl, f).empty()) return false;
    if (outer && !strictlyInside(father.points, *outer)) return false;
    for (const int c : fatherBelow ? e.upper : e.lower) {
      const auto& child = cl.contours[static_cast<size_t>(c)];
      if (child.hole || !contour::childrenOf(cl, c).empty() || !strictlyInside(child.points, outer ? *outer : father.points))
        return false;
    }
    return true;
  }

  // The stepped ring around the dilated union of the event's regions (a merge of bars flush
  // with the bridge they carry, across their gap: no cut, and the intermediate contour's
  // parts lag through the bars): the children's walls up to the ring, the ring under the
  // union, and the father banded to it. Only where one side is a single contour.
  bool dilatedRing(const LayerEvent& e) {
    if ((e.lower.size() == 1) == (e.upper.size() == 1)) return false;
    std::vector<const std::vector<Vec2>*> loops;
    for (const int a : e.lower) loops.push_back(&lo_.contours[static_cast<size_t>(a)].points);
    for (const int b : e.upper) loops.push_back(&hi_.contours[static_cast<size_t>(b)].points);
    const std::optional<std::vector<Vec2>> u = unionContour(loops, o_.division.chordSpacing / 2, 1);
    if (!u || !ringApplies(e, &*u)) return false;
    const size_t unboundedFrom = unbounded_;
    return steppedRing(e, &*u) && unbounded_ == unboundedFrom;
  }

  bool steppedRing(const LayerEvent& e, const std::vector<Vec2>* outer = nullptr) {
    if (!ringApplies(e, outer)) return false;
    const bool fatherBelow = e.lower.size() == 1;
    const Layer& fl = fatherBelow ? lo_ : hi_;
    const Layer& cl = fatherBelow ? hi_ : lo_;
    const int f = fatherBelow ? e.lower[0] : e.upper[0];
    const std::vector<int>& children = fatherBelow ? e.upper : e.lower;
    const auto& father = fl.contours[static_cast<size_t>(f)];
    const std::vector<Vec2>& rimLoop = outer ? *outer : father.points;
    contour::Region ring{&rimLoop};
    for (const int c : children) ring.push_back(&cl.contours[static_cast<size_t>(c)].points);
    const int direction = fatherBelow ? 1 : -1;
    const double h = offsetOf(ring, fl.z, direction);
    const double z = h > 0 && h < std::abs(hi_.z - lo_.z) ? fl.z + direction * h : 0.5 * (lo_.z + hi_.z);
    const size_t trianglesBefore = out_.triangles.size(), extraBefore = out_.extra.size();
    const IdLoop rim = copyAt(rimLoop, z);
    std::vector<IdLoop> feet;
    for (const int c : children) feet.push_back(copyAt(cl.contours[static_cast<size_t>(c)].points, z));
    std::vector<CapLoop> loops{{&rimLoop, &rim}};
    for (size_t k = 0; k < children.size(); ++k) loops.push_back({ring[k + 1], &feet[k]});
    try {
      const auto tris = capTriangles(loops, fatherBelow);
      out_.triangles.insert(out_.triangles.end(), tris.begin(), tris.end());
    } catch (const Error&) {
      out_.triangles.resize(trianglesBefore);
      out_.extra.resize(extraBefore);
      return false;
    }
    const std::vector<IdLoop>& fIds = fatherBelow ? loIds_ : hiIds_;
    const std::vector<IdLoop>& cIds = fatherBelow ? hiIds_ : loIds_;
    if (!outer) wall(father.points, fIds[static_cast<size_t>(f)], rim, fatherBelow);
    else if (fatherBelow) ruledBand(father.points, fIds[static_cast<size_t>(f)], *outer, rim);
    else ruledBand(*outer, rim, father.points, fIds[static_cast<size_t>(f)]);
    for (size_t k = 0; k < children.size(); ++k)
      wall(*ring[k + 1], cIds[static_cast<size_t>(children[k])], feet[k], !fatherBelow);
    return true;
  }

  // A vertical wall between a loop on its layer and its copy in the slab; onLower: the
  // layer is the slab's lower one.
  void wall(const std::vector<Vec2>& loop, const IdLoop& onLayer, const IdLoop& copy, bool onLower) {
    if (onLower) ruledBand(loop, onLayer, loop, copy);
    else ruledBand(loop, copy, loop, onLayer);
  }

  void unresolvable(const LayerEvent& e) {
    // Last resort: close both sides flat; the surface stays closed, the slab is lost there.
    ++out_.stats.unresolved;
    for (const int a : e.lower) cap(lo_, loIds_, a, true, false);
    for (const int b : e.upper) cap(hi_, hiIds_, b, false, false);
  }

  // The last division's parts' bands (from partStarts_ on) cross one another: a chord that
  // leaves part of a child on the wrong side, a cusp bulging past it. Parts that all step
  // onto their children are walls in disjoint parts and cannot cross.
  bool partsCross(const LayerEvent& e) {
    return (e.lower.size() == 1) != (e.upper.size() == 1) && !partStarts_.empty() && !allPartsStep_ && meets(partStarts_);
  }

  // Takes the slab's triangles, extra vertices, plain bands and band counts added since the
  // marks off and tries `attempt` in their place; where it fails, whatever it added is
  // dropped and what was taken is put back (so a discarded attempt's re-tiled bands do
  // not count).
  // unboundedFrom: the count of unbounded bands before the tail (the attempt's own are added to it).
  template <typename Attempt>
  bool replaceTail(size_t from, size_t extraFrom, size_t bandsFrom, size_t unboundedFrom, Attempt attempt) {
    const std::vector<Triangle> triangles(out_.triangles.begin() + static_cast<std::ptrdiff_t>(from), out_.triangles.end());
    const std::vector<Vec3> extra(out_.extra.begin() + static_cast<std::ptrdiff_t>(extraFrom), out_.extra.end());
    const std::vector<PlainBand> bands(plainBands_.begin() + static_cast<std::ptrdiff_t>(bandsFrom), plainBands_.end());
    const size_t retiled = out_.stats.retiledBands, untangled = out_.stats.untangledBands, folded = out_.stats.foldedBands;
    const size_t unbounded = unbounded_;
    auto truncate = [&] {
      out_.triangles.resize(from);
      out_.extra.resize(extraFrom);
      plainBands_.resize(bandsFrom);
    };
    truncate();
    unbounded_ = unboundedFrom;
    if (attempt()) return true;
    truncate();
    out_.stats.retiledBands = retiled;
    out_.stats.untangledBands = untangled;
    out_.stats.foldedBands = folded;
    unbounded_ = unbounded;
    out_.triangles.insert(out_.triangles.end(), triangles.begin(), triangles.end());
    out_.extra.insert(out_.extra.end(), extra.begin(), extra.end());
    plainBands_.insert(plainBands_.end(), bands.begin(), bands.end());
    return false;
  }

  void branching(const LayerEvent& e) {
    const size_t trianglesBefore = out_.triangles.size(), extraBefore = out_.extra.size(), bandsBefore = plainBands_.size();
    const size_t unboundedBefore = unbounded_;
    bool ok = false;
    if (o_.forceFallback) {
    } else if (e.lower.size() == 1 && e.upper.size() > 1) {
      const int f = e.lower[0];
      ok = divide(lo_.contours[static_cast<size_t>(f)].points, loIds_[static_cast<size_t>(f)], lo_.z, holesOf(lo_, f), hi_, hiIds_,
                  e.upper, true);
    } else if (e.upper.size() == 1 && e.lower.size() > 1) {
      const int f = e.upper[0];
      ok = divide(hi_.contours[static_cast<size_t>(f)].points, hiIds_[static_cast<size_t>(f)], hi_.z, holesOf(hi_, f), lo_, loIds_,
                  e.lower, false);
    }
    else ok = pairwiseParts(e);
    if (!ok) plainBands_.resize(bandsBefore);
    // Bands that cross: the stepped ring where the children lie inside the father, else the
    // intermediate contour (a crumb of base merging with an arm's end across a 0.07 mm gap:
    // the only cut ran through both and gave the crumb the arm's end) if its bands do not
    // cross; otherwise the division is kept.
    if (ok && !o_.forceFallback && partsCross(e)) {
      const char* how = nullptr;
      if (ringApplies(e) && replaceTail(trianglesBefore, extraBefore, bandsBefore, unboundedBefore, [&] { return steppedRing(e); }))
        how = "stepped ring, ";
      else if (replaceTail(trianglesBefore, extraBefore, bandsBefore, unboundedBefore,
                           [&] { return intermediateContour(e) && !meets(fallbackStarts_); }))
        how = "";
      if (how) {
        ++out_.stats.fallbacks;
        out_.stats.notes.push_back(std::string("fallback (") + how + "the division's bands crossed) at z " +
                                   std::to_string(lo_.z) + "-" + std::to_string(hi_.z) + ": " + eventName(e.kind));
        return;
      }
    }
    // A part's band that leaves the footprint (a merge across a gap whose cut leaves a
    // part's band lagging through a bar): the stepped ring, else the intermediate contour,
    // where its bands stay inside and do not cross.
    if (ok && !o_.forceFallback && unbounded_ > unboundedBefore) {
      const char* how = nullptr;
      if (ringApplies(e) && replaceTail(trianglesBefore, extraBefore, bandsBefore, unboundedBefore, [&] { return steppedRing(e); }))
        how = "stepped ring, ";
      else if (replaceTail(trianglesBefore, extraBefore, bandsBefore, unboundedBefore, [&] { return dilatedRing(e); }))
        how = "ring round the union, ";
      else if (replaceTail(trianglesBefore, extraBefore, bandsBefore, unboundedBefore, [&] {
                 return intermediateContour(e) && unbounded_ == unboundedBefore && !meets(fallbackStarts_);
               }))
        how = "";
      if (how) {
        ++out_.stats.fallbacks;
        out_.stats.notes.push_back(std::string("fallback (") + how + "a part's band left the slab's footprint) at z " +
                                   std::to_string(lo_.z) + "-" + std::to_string(hi_.z) + ": " + eventName(e.kind));
        return;
      }
    }
    if (ok) {
      if (unbounded_ > unboundedBefore) noteUnbounded(e);
      return;
    }
    const bool nested = !o_.forceFallback && (e.lower.size() == 1) != (e.upper.size() == 1) && steppedRing(e);
    bool fell = nested || intermediateContour(e);
    // No intermediate contour, or its bands leave the footprint (bars flush with the bridge
    // they stand on, 0.7 mm apart): the ring round the dilated union instead.
    if (!nested && !o_.forceFallback && (!fell || unbounded_ > unboundedBefore) &&
        replaceTail(trianglesBefore, extraBefore, bandsBefore, unboundedBefore, [&] { return dilatedRing(e); }))
      fell = true;
    out_.stats.notes.push_back(std::string(nested ? "fallback (stepped ring)" : fell ? "fallback" : "unresolved") + " at z " + std::to_string(lo_.z) + "-" +
                               std::to_string(hi_.z) + ": " + eventName(e.kind) + " " + std::to_string(e.lower.size()) +
                               " -> " + std::to_string(e.upper.size()) + (lo_.contours[static_cast<size_t>(e.lower[0])].hole ? " (holes)" : ""));
    if (fell && unbounded_ > unboundedBefore) noteUnbounded(e);
    if (fell) ++out_.stats.fallbacks;
    else unresolvable(e);
  }

  void noteUnbounded(const LayerEvent& e) {
    out_.stats.notes.push_back("unbounded band at z " + std::to_string(lo_.z) + "-" + std::to_string(hi_.z) + ": " +
                               eventName(e.kind) + " " + std::to_string(e.lower.size()) + " -> " + std::to_string(e.upper.size()));
  }

  void handle(const LayerEvent& e) {
    StackSurfaceStats& s = out_.stats;
    switch (e.kind) {
      case EventKind::OneToOne: {
        ++s.oneToOne;
        const size_t a = static_cast<size_t>(e.lower[0]), b = static_cast<size_t>(e.upper[0]);
        const bool holes = !contour::childrenOf(lo_, e.lower[0]).empty() || !contour::childrenOf(hi_, e.upper[0]).empty();
        const size_t from = out_.triangles.size(), extraFrom = out_.extra.size(), unboundedFrom = unbounded_;
        band(lo_.contours[a].points, loIds_[a], hi_.contours[b].points, hiIds_[b], holes ? Step::None : Step::MidHeight);
        // A band that leaves the footprint though its minimal-area band was tried: where one
        // loop lies inside the other, the step (wall and flat ring), whatever their areas.
        if (!stepped_ && !holes && unbounded_ > unboundedFrom) {
          anyStep_ = true;
          const bool stepped = replaceTail(from, extraFrom, plainBands_.size(), unboundedFrom, [&] {
            band(lo_.contours[a].points, loIds_[a], hi_.contours[b].points, hiIds_[b], Step::MidHeight);
            return stepped_ && unbounded_ == unboundedFrom;
          });
          anyStep_ = false;
          if (!stepped) stepped_ = false;
          else ++s.boundedSteps;
          if (!stepped) noteUnbounded(e);
        }
        if (!stepped_)
          plainBands_.push_back({from, out_.triangles.size(), &lo_.contours[a].points, &loIds_[a], &hi_.contours[b].points, &hiIds_[b], true});
        return;
      }
      case EventKind::Birth: {
        ++s.births;
        const Contour& c = hi_.contours[static_cast<size_t>(e.upper[0])];
        if (c.hole && c.parent >= 0 && born_.count(c.parent)) return;  // inside its parent's cap
        cap(hi_, hiIds_, e.upper[0], false, !c.hole);
        return;
      }
      case EventKind::Death: {
        ++s.deaths;
        const Contour& c = lo_.contours[static_cast<size_t>(e.lower[0])];
        if (c.hole && c.parent >= 0 && dead_.count(c.parent)) return;
        cap(lo_, loIds_, e.lower[0], true, !c.hole);
        return;
      }
      case EventKind::SimpleDivision: ++s.simpleDivisions; break;
      case EventKind::ComplexDivision: ++s.complexDivisions; break;
      case EventKind::SimpleMerge: ++s.simpleMerges; break;
      case EventKind::ComplexMerge: ++s.complexMerges; break;
      case EventKind::ManyToMany: ++s.manyToMany; break;
    }
    branching(e);
  }

  // Triangles [from, to) of out_.triangles that meet a triangle outside that range sharing
  // no vertex with it; leaningOnly: only the range's triangles with an edge between the
  // layers longer than kLeanRatio slabs are tested.
  bool rangeMeetsOthers(size_t from, size_t to, bool leaningOnly) {
    constexpr double kLeanRatio = 4;
    const double lean2 = std::pow(kLeanRatio * (hi_.z - lo_.z), 2);
    std::vector<size_t> tested;
    for (size_t t = from; t < to; ++t) {
      if (leaningOnly) {
        bool leans = false;
        for (size_t k = 0; k < 3 && !leans; ++k) {
          const Vec3 p = position(out_.triangles[t][k]), q = position(out_.triangles[t][(k + 1) % 3]);
          leans = p.z != q.z && (p.x - q.x) * (p.x - q.x) + (p.y - q.y) * (p.y - q.y) > lean2;
        }
        if (!leans) continue;
      }
      tested.push_back(t);
    }
    if (tested.empty()) return false;
    std::vector<Box> boxes;
    Box all = boxOf(out_.triangles[tested[0]]);
    for (const size_t t : tested) {
      boxes.push_back(boxOf(out_.triangles[t]));
      all.first = {std::min(all.first.x, boxes.back().first.x), std::min(all.first.y, boxes.back().first.y), all.first.z};
      all.second = {std::max(all.second.x, boxes.back().second.x), std::max(all.second.y, boxes.back().second.y), all.second.z};
    }
    all.first.z = lo_.z;
    all.second.z = hi_.z;
    for (size_t o = 0; o < out_.triangles.size(); ++o) {
      if (o >= from && o < to) continue;
      const Triangle& ot = out_.triangles[o];
      const Box ob = boxOf(ot);
      if (apart(ob, all)) continue;
      for (size_t k = 0; k < tested.size(); ++k) {
        const Triangle& n = out_.triangles[tested[k]];
        if (apart(ob, boxes[k]) || std::find_first_of(ot.begin(), ot.end(), n.begin(), n.end()) != ot.end()) continue;
        if (trianglesIntersect(position(ot[0]), position(ot[1]), position(ot[2]), position(n[0]), position(n[1]), position(n[2])))
          return true;
      }
    }
    return false;
  }

  // An adaptive band that does not fold on itself may still lag across a pocket of its
  // upper loop and lean over another loop's band (a knob beside a strip of base that grows
  // under a tilted face): where a leaning triangle of a one-to-one band meets another
  // triangle of the slab, the band is tiled again by minimal area, kept if none of its
  // triangles meets one. So is a division part's band (a strip of base merging with the
  // arch along a bent cut whose legs hug a bulge of the arch's contour lagged across the
  // strip and over the arch's band), and there, the parts being few, where any of its
  // triangles meets one: the arch's band beside a crumb of base that parts from it across
  // a 0.1 mm gap rose across the crumb's wall by a few hundredths of a mm.
  void relieveLeaningBands() {
    for (auto it = plainBands_.rbegin(); it != plainBands_.rend(); ++it) {
      const PlainBand& pb = *it;
      if (pb.to == pb.from || !rangeMeetsOthers(pb.from, pb.to, pb.leaningOnly)) continue;
      const auto& p = *pb.p;
      const auto& q = *pb.q;
      bool folds = false;
      const std::vector<BandTriangle> tiled = tileMinimalArea(p, q, &folds);
      if (folds) continue;  // it would cross itself instead: the adaptive band stays
      const std::vector<Triangle> old(out_.triangles.begin() + static_cast<std::ptrdiff_t>(pb.from),
                                      out_.triangles.begin() + static_cast<std::ptrdiff_t>(pb.to));
      const std::vector<Triangle> after(out_.triangles.begin() + static_cast<std::ptrdiff_t>(pb.to), out_.triangles.end());
      out_.triangles.resize(pb.from);
      const int m = static_cast<int>(p.size());
      for (const auto& t : tiled) {
        Triangle tri;
        for (size_t k = 0; k < 3; ++k)
          tri[k] = t[k] < m ? (*pb.pid)[static_cast<size_t>(t[k])] : (*pb.qid)[static_cast<size_t>(t[k] - m)];
        out_.triangles.push_back(tri);
      }
      const size_t to = out_.triangles.size();
      out_.triangles.insert(out_.triangles.end(), after.begin(), after.end());
      if (!rangeMeetsOthers(pb.from, to, false)) {
        ++out_.stats.retiledBands;
        continue;
      }
      out_.triangles.resize(pb.from);  // no better: the adaptive band back
      out_.triangles.insert(out_.triangles.end(), old.begin(), old.end());
      out_.triangles.insert(out_.triangles.end(), after.begin(), after.end());
    }
  }

  struct PlainBand {
    size_t from, to;  // triangles [from, to)
    const std::vector<Vec2>* p;  // the lower loop (a contour or a division part) and its ids
    const IdLoop* pid;
    const std::vector<Vec2>* q;  // the upper loop
    const IdLoop* qid;
    bool leaningOnly;  // only its leaning triangles are tested (the many one-to-one bands)
  };

  const Layer& lo_;
  const Layer& hi_;
  const std::vector<IdLoop>& loIds_;
  const std::vector<IdLoop>& hiIds_;
  const StackSurfaceOptions& o_;
  std::set<int> born_, dead_;
  std::vector<std::pair<int, int>> pairs_;  // kept overlaps (lower, upper)
  std::unordered_map<uint32_t, Vec3> positions_;  // layer vertex id -> position, filled on demand
  std::vector<size_t> partStarts_;  // the last division's first triangle of each part's band (and raised wall)
  bool allPartsStep_ = false;       // ... and whether every part stepped onto its child
  std::vector<PlainBand> plainBands_;  // ruled bands of one-to-one pairs and division parts, in order
  std::deque<Ring> partRings_;         // the division parts plainBands_ points to
  std::vector<size_t> fallbackStarts_;  // the last intermediate contour's bands and parts
  bool stepped_ = false;            // the last band() was a step (wall and ring), not a ruled band
  bool anyStep_ = false;            // band() steps wherever one loop lies inside the other, whatever their areas
  size_t unbounded_ = 0;            // ruled bands of the slab kept though they leave its footprint
  std::optional<SlabFootprint> footprint_;  // rasterised when a leaning triangle is first tested
  SlabOutput out_;
};

}  // namespace

StackSurface surfaceFromContours(const Container& container, const StackSurfaceOptions& options) {
  StackSurface result;
  const size_t L = container.layers.size();
  result.stats.layers = L;
  // Every contour point is one mesh vertex, shared by the slab below and the slab above.
  std::vector<std::vector<IdLoop>> ids(L);
  for (size_t l = 0; l < L; ++l) {
    const Layer& layer = container.layers[l];
    result.stats.contours += layer.contours.size();
    for (const Contour& c : layer.contours) {
      if (c.points.size() < 3) throwBadInput("layer " + std::to_string(l), "a contour with fewer than 3 points");
      IdLoop loop;
      for (const Vec2 p : c.points) {
        loop.push_back(static_cast<uint32_t>(result.mesh.vertices.size()));
        result.mesh.vertices.push_back({p.x, p.y, layer.z});
      }
      ids[l].push_back(std::move(loop));
    }
  }
  if (result.mesh.vertices.size() >= kExtra) throwUnsupported("contour stack", "too many points for one mesh");
  // Slab s lies between layer s-1 and layer s; the first and last are against nothing.
  const size_t slabs = L + 1;
  std::vector<SlabOutput> outputs(slabs);
  const std::vector<IdLoop> none;
  auto buildSlab = [&](size_t s) {
    const Layer below = s == 0 ? Layer{container.layers[0].z, {}} : Layer{};
    const Layer above = s == L ? Layer{container.layers[L - 1].z, {}} : Layer{};
    const Layer& lo = s == 0 ? below : container.layers[s - 1];
    const Layer& hi = s == L ? above : container.layers[s];
    const std::vector<IdLoop>& loIds = s == 0 ? none : ids[s - 1];
    const std::vector<IdLoop>& hiIds = s == L ? none : ids[s];
    outputs[s] = SlabBuilder(lo, loIds, hi, hiIds, options).build();
  };
  if (L > 0) {
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const unsigned threads = std::min<unsigned>(options.threads > 0 ? static_cast<unsigned>(options.threads) : hw,
                                                static_cast<unsigned>(slabs));
    std::atomic<size_t> next{0};
    std::exception_ptr failure;
    std::atomic<bool> failed{false};
    auto work = [&] {
      for (size_t s = next++; s < slabs; s = next++) {
        try {
          buildSlab(s);
        } catch (...) {
          if (!failed.exchange(true)) failure = std::current_exception();
        }
      }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
  }
  for (auto& out : outputs) {
    const uint32_t base = static_cast<uint32_t>(result.mesh.vertices.size());
    result.mesh.vertices.insert(result.mesh.vertices.end(), out.extra.begin(), out.extra.end());
    for (Triangle t : out.triangles) {
      for (uint32_t& v : t)
        if (v & kExtra) v = base + (v & ~kExtra);
      result.mesh.triangles.push_back(t);
    }
    result.stats += out.stats;
  }
  return result;
}

}  // namespace divitor::surface
