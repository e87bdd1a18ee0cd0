#pragma once
// The metal needle reference marks. Each cast carries one needle, a thin vertical
// cylinder set into the base's posterior area on the patient's right, behind the last
// molars of both arches, rising out of the base face to a tip on the occlusal plane
// (z = 0). Both needles stand on the same (x, y), so in occlusion their tips coincide:
// the distance between the tips in the scan is the occlusal distance.
#include "core/phantom/arch_model.h"
#include "core/phantom/solid_primitives.h"

namespace divitor::phantom {

struct ReferenceMark {
  VerticalCylinder needle;
  Vec3 tip;     // the end on the occlusal plane
  Vec3 toTip;   // unit, along the needle towards its tip
};

constexpr double kNeedleRadius = 0.6;  // mm
constexpr double kNeedleDepth = 6.0;   // mm set into the base

// (x, y) of the marks: 3 mm behind the most posterior crown of either arch, halfway
// between the two arch curves. Pre: both arches laid out.
Vec2 referenceMarkPosition(const ArchLayout& maxillary, const ArchLayout& mandible);

ReferenceMark referenceMark(const ArchLayout& arch, Vec2 position);

}  // namespace divitor::phantom
