#include "core/phantom/needles.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace divitor::phantom {

Vec2 referenceMarkPosition(const ArchLayout& maxillary, const ArchLayout& mandible, const CastVariation& variation) {
  double back = -INFINITY;
  for (const ArchLayout* arch : {&maxillary, &mandible})
    for (const ToothModel& t : arch->teeth)
      back = std::max(back, t.placement.centre.y + std::max(t.spec.mesiodistal, t.spec.vestibulolingual) / 2);
  const double y = back + 3.0 + kNeedleRadius;
  double x = 0;
  if (variation.needleMount == NeedleMount::InAir) {
    for (const ArchLayout* arch : {&maxillary, &mandible}) {
      const Parabola& c = arch->parameters.curve;
      x = std::min(x, -std::sqrt((y - c.y0) / c.c) - variation.baseHalfWidth - 3.0 - kNeedleRadius);
    }
    return {x, y};
  }
  for (const ArchLayout* arch : {&maxillary, &mandible}) {
    const Parabola& c = arch->parameters.curve;
    x += -std::sqrt((y - c.y0) / c.c) / 2;  // patient's right: x < 0
  }
  return {x, y};
}

ReferenceMark referenceMark(const ArchLayout& arch, Vec2 position, const CastVariation& variation, double backFaceZ) {
  const ArchParameters& p = arch.parameters;
  const int which = arch.jaw == Jaw::Maxillary ? 0 : 1;
  const double lean = variation.needleLeanDeg[which] * std::numbers::pi / 180;
  const double azimuth = variation.needleLeanAzimuth[which] * std::numbers::pi / 180;
  ReferenceMark m;
  m.tip = {position.x, position.y, 0};
  m.toTip = {std::sin(lean) * std::cos(azimuth), std::sin(lean) * std::sin(azimuth), p.up * std::cos(lean)};
  // Length along the box axis: into the base by kNeedleDepth, or past the back face.
  const double reach = variation.needleMount == NeedleMount::InAir ? std::fabs(backFaceZ) + 3.0
                                                                    : std::fabs(p.faceZ) + variation.ridgeHeight + kNeedleDepth;
  const double length = reach / std::cos(lean);
  m.needle = Cylinder{m.tip - m.toTip * length, m.toTip, kNeedleRadius, length};
  return m;
}

}  // namespace divitor::phantom
