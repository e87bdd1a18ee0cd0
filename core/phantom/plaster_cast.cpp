#include "core/phantom/plaster_cast.h"

#include <algorithm>
#include <cmath>

#include "core/error/error.h"
#include "core/phantom/random_stream.h"

namespace divitor::phantom {

Material CastModel::materialAt(Vec3 p) const {
  if (bound(mark.needle, p) < 0) return Material::Metal;
  for (const Solid& s : otherMetal)
    if (bound(s, p) < 0) return Material::Metal;
  bool inPlaster = false;
  for (const Solid& s : plaster)
    if (bound(s, p) < 0) {
      inPlaster = true;
      break;
    }
  if (!inPlaster) return Material::Air;
  for (const Sphere& b : bubbles)
    if (bound(b, p) < 0) return Material::Air;
  return Material::Plaster;
}

Box3 CastModel::bounds() const {
  Box3 b = box(Solid{mark.needle});
  for (const Solid& s : plaster) b.extend(box(s));
  for (const Solid& s : otherMetal) b.extend(box(s));
  return b;
}

namespace {

// The largest reach of any crown's footprint from the tooth curve, so the ridge carries
// every crown whatever its rotation.
double widestCrown(const std::vector<ToothModel>& teeth) {
  double w = 0;
  for (const ToothModel& t : teeth) w = std::max(w, std::max(t.spec.mesiodistal, t.spec.vestibulolingual) / 2);
  return w;
}

// |x| of the most distal crown's far end along the curve (the ridge ends there).
double ridgeEnd(const std::vector<ToothModel>& teeth, const Parabola& curve) {
  double x = 0;
  for (const ToothModel& t : teeth) x = std::max(x, std::fabs(t.placement.centre.x) + t.spec.mesiodistal / 2);
  return std::min(x, curve.xEnd);
}

// The base's form on its back (table) side: rounded or chamfered edges, or the trimmed
// art portion's back cut, square to the midline where the centre line ends, and a heel
// cut across each back corner with legs baseEdge along the back and the side.
void shapeBase(ArchBand& base, const CastVariation& v, bool backHigh) {
  base.backHigh = backHigh;
  if (v.baseForm == BaseForm::Rounded || v.baseForm == BaseForm::Chamfered) {
    base.edge = v.baseForm == BaseForm::Rounded ? BandEdge::Rounded : BandEdge::Chamfered;
    base.edgeSize = v.baseEdge;
  } else if (v.baseForm == BaseForm::Trimmed) {
    const Parabola& c = base.curve;
    const double yEnd = c.y0 + c.c * c.xEnd * c.xEnd, corner = c.xEnd + base.halfWidth;
    const double r = std::sqrt(0.5);
    base.cuts.push_back({{0, 1}, yEnd});
    base.cuts.push_back({{r, r}, r * (corner + yEnd - v.baseEdge)});
    base.cuts.push_back({{-r, r}, r * (corner + yEnd - v.baseEdge)});
  }
}

}  // namespace

CastModel buildCast(const ArchLayout& arch, Vec2 markPosition, uint64_t seed, const CastVariation& v) {
  CastModel cast;
  cast.jaw = arch.jaw;
  cast.parameters = arch.parameters;
  cast.variation = v;
  cast.teeth = arch.teeth;
  Parabola& curve = cast.parameters.curve;
  const ArchParameters& p = cast.parameters;
  const bool inAir = v.needleMount == NeedleMount::InAir;
  // The base reaches behind the mark; a needle held in air stands beside it instead.
  curve.xEnd = std::sqrt((markPosition.y + 4.0 - curve.y0) / curve.c);
  const double face = p.faceZ, ridgeFoot = face - p.up * v.ridgeHeight, back = ridgeFoot - p.up * v.baseThickness;
  cast.base = ArchBand{curve, v.baseHalfWidth, std::min(ridgeFoot, back), std::max(ridgeFoot, back)};
  shapeBase(cast.base, v, back > ridgeFoot);
  if (v.ridgeHeight > 0) {
    Parabola ridgeCurve = curve;
    ridgeCurve.xEnd = ridgeEnd(cast.teeth, curve);
    const double halfWidth = std::min(v.baseHalfWidth - 0.5, std::max(v.ridgeHalfWidth, widestCrown(cast.teeth) + 0.3));
    // The ridge reaches 0.1 mm into the base so the union has no seam.
    const double foot = ridgeFoot - p.up * 0.1;
    cast.ridge = ArchBand{ridgeCurve, halfWidth, std::min(face, foot), std::max(face, foot)};
    if (cast.jaw == Jaw::Maxillary && v.palateFill > 0) {
      // The palate fills the arch's inside up to palateFill of the ridge, on a base that is
      // solid under it (a maxillary base is a block; only the mandible's has the tongue space).
      const double yBack = curve.y0 + curve.c * ridgeCurve.xEnd * ridgeCurve.xEnd;
      const double yc = (curve.y0 + yBack) / 2, b = (yBack - curve.y0) / 2;
      const double a = 0.8 * std::sqrt((yc - curve.y0) / curve.c);
      const double top = ridgeFoot + p.up * v.palateFill * v.ridgeHeight;
      cast.palate = EllipticColumn{{0, yc}, 0, a, b, std::min(back, top), std::max(back, top)};
    }
  }
  cast.mark = referenceMark(arch, markPosition, v, cast.backFaceZ());
  if (!inAir) {
    // The needle must stand in plaster, clear of the base's edge.
    const double edge = std::fabs(bound(cast.base, Vec3{markPosition.x, markPosition.y, (cast.base.zLow + cast.base.zHigh) / 2}));
    if (edge < kNeedleRadius + 1.0)
      throw Error(ErrorKind::Internal, jawName(arch.jaw), "reference mark too close to the base's edge");
  }
  const char* jawLabel = arch.jaw == Jaw::Maxillary ? "bubbles-maxillary" : "bubbles-mandible";
  placeBubbles(cast.base, cast.mark, v.baseBubbles, seed, jawLabel, cast.bubbles);
  // Bubbles in crowns: small ones inside a crown's column, clear of its surface.
  for (int n = 0; n < v.crownBubbles && !cast.teeth.empty(); ++n) {
    RandomStream pick(seed, std::string(jawLabel) + "-crown", static_cast<uint64_t>(n));
    const ToothModel& t = cast.teeth[static_cast<size_t>(pick.uniform() * static_cast<double>(cast.teeth.size())) % cast.teeth.size()];
    placeBubbles(t.solids.front(), cast.mark, 1, seed, std::string(jawLabel) + "-crown-" + std::to_string(n), cast.bubbles, 0.5);
  }
  cast.plaster.push_back(cast.base);
  if (cast.ridge) cast.plaster.push_back(*cast.ridge);
  if (cast.palate) cast.plaster.push_back(*cast.palate);
  for (const ToothModel& t : cast.teeth) cast.plaster.insert(cast.plaster.end(), t.solids.begin(), t.solids.end());
  // Nodules: plaster beads stuck on the base's side faces.
  RandomStream nodules(seed, std::string(jawLabel) + "-nodules");
  for (int n = 0, attempt = 0; n < v.nodules && attempt < 10000; ++attempt) {
    const Box3 b = box(Solid{cast.base});
    const Vec3 q{nodules.uniform(b.lo.x, b.hi.x), nodules.uniform(b.lo.y, b.hi.y), nodules.uniform(b.lo.z + 1, b.hi.z - 1)};
    if (std::fabs(bound(cast.base, q)) > 0.1) continue;
    cast.plaster.push_back(Sphere{q, nodules.uniform(0.4, 0.9)});
    ++n;
  }
  if (v.extraMetal) {
    // A box screw on the patient's left, behind the base, beside the cast: metal that is no mark.
    const double x = curve.xEnd + v.baseHalfWidth + 3.0;
    const double z = (cast.base.zLow + cast.base.zHigh) / 2;
    cast.otherMetal.push_back(Cylinder{{x, markPosition.y, z - 2.0}, {0, 0, 1}, 1.5, 4.0});
  }
  return cast;
}

}  // namespace divitor::phantom
