#include "core/phantom/needles.h"

#include <algorithm>
#include <cmath>

namespace divitor::phantom {

Vec2 referenceMarkPosition(const ArchLayout& maxillary, const ArchLayout& mandible) {
  double back = -INFINITY;
  for (const ArchLayout* arch : {&maxillary, &mandible})
    for (const ToothModel& t : arch->teeth)
      back = std::max(back, t.placement.centre.y + std::max(t.spec.mesiodistal, t.spec.vestibulolingual) / 2);
  const double y = back + 3.0 + kNeedleRadius;
  double x = 0;
  for (const ArchLayout* arch : {&maxillary, &mandible}) {
    const Parabola& c = arch->parameters.curve;
    x += -std::sqrt((y - c.y0) / c.c) / 2;  // patient's right: x < 0
  }
  return {x, y};
}

ReferenceMark referenceMark(const ArchLayout& arch, Vec2 position) {
  const ArchParameters& p = arch.parameters;
  const double inner = 0, outer = p.faceZ - p.up * kNeedleDepth;
  ReferenceMark m;
  m.needle = VerticalCylinder{position, kNeedleRadius, std::min(inner, outer), std::max(inner, outer)};
  m.tip = {position.x, position.y, 0};
  m.toTip = {0, 0, p.up};
  return m;
}

}  // namespace divitor::phantom
