#pragma once
// The metal needle reference marks. Each cast carries one needle, a thin cylinder behind
// the last molars of both arches on the patient's right, whose tip lies on the occlusal
// plane (z = 0). Both tips lie on the same (x, y), so in occlusion they coincide: the
// distance between the tips in the scan is the occlusal distance. The box holds a needle
// one of two ways (CastVariation::needleMount):
//   in-base  set kNeedleDepth into the base, halfway between the two arch curves, rising
//            out of the base face to the tip;
//   in-air   held by the box beside the cast, outside the base's footprint, reaching from
//            beyond the base's back face to the tip: both ends in air.
// Either may lean from the box axis (about its tip, so the tips still coincide).
#include "core/phantom/arch_model.h"
#include "core/phantom/cast_variation.h"
#include "core/phantom/solid_primitives.h"

namespace divitor::phantom {

struct ReferenceMark {
  Cylinder needle;  // axis from the far end to the tip
  Vec3 tip;     // the end on the occlusal plane
  Vec3 toTip;   // unit, along the needle towards its tip
};

constexpr double kNeedleRadius = 0.6;  // mm
constexpr double kNeedleDepth = 6.0;   // mm set into the base

// (x, y) of the marks: 3 mm behind the most posterior crown of either arch, halfway
// between the two arch curves (in-base), or 3 mm outside the wider base's outer edge
// there (in-air). Pre: both arches laid out.
Vec2 referenceMarkPosition(const ArchLayout& maxillary, const ArchLayout& mandible, const CastVariation& variation = {});

// backFaceZ: the occlusal-frame z of the base's back face (the needle in air reaches 3 mm
// beyond it).
ReferenceMark referenceMark(const ArchLayout& arch, Vec2 position, const CastVariation& variation = {},
                            double backFaceZ = 0);

}  // namespace divitor::phantom
