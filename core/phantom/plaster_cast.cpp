#include "core/phantom/plaster_cast.h"

#include <cmath>

#include "core/error/error.h"

namespace divitor::phantom {

Material CastModel::materialAt(Vec3 p) const {
  if (bound(mark.needle, p) < 0) return Material::Metal;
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
  return b;
}

CastModel buildCast(const ArchLayout& arch, Vec2 markPosition, uint64_t seed) {
  CastModel cast;
  cast.jaw = arch.jaw;
  cast.parameters = arch.parameters;
  cast.teeth = arch.teeth;
  Parabola& curve = cast.parameters.curve;
  curve.xEnd = std::sqrt((markPosition.y + 4.0 - curve.y0) / curve.c);
  const double face = cast.parameters.faceZ, back = face - cast.parameters.up * kBaseThickness;
  cast.base = ArchBand{curve, kBaseHalfWidth, std::min(face, back), std::max(face, back)};
  cast.mark = referenceMark(arch, markPosition);
  // The needle must stand in plaster, clear of the base's edge.
  const double edge = std::fabs(bound(cast.base, Vec3{markPosition.x, markPosition.y, (face + back) / 2}));
  if (edge < kNeedleRadius + 1.0)
    throw Error(ErrorKind::Internal, jawName(arch.jaw), "reference mark too close to the base's edge");
  cast.bubbles = placeBubbles(cast.base, cast.mark, kBubbleCount, seed, arch.jaw == Jaw::Maxillary ? "bubbles-maxillary"
                                                                                                   : "bubbles-mandible");
  cast.plaster.push_back(cast.base);
  for (const ToothModel& t : cast.teeth) cast.plaster.insert(cast.plaster.end(), t.solids.begin(), t.solids.end());
  return cast;
}

}  // namespace divitor::phantom
