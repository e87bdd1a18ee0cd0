#pragma once
// One plaster cast in the occlusal frame: the horseshoe base, its 14 crowns, its needle
// mark and the air bubbles trapped in it. What is where:
//   metal   inside the needle;
//   plaster inside the base or a crown and not inside a bubble;
//   air     elsewhere.
#include <cstdint>
#include <vector>

#include "core/phantom/arch_model.h"
#include "core/phantom/bubbles.h"
#include "core/phantom/needles.h"
#include "core/phantom/solid_primitives.h"

namespace divitor::phantom {

enum class Material { Air, Plaster, Metal };

struct CastModel {
  Jaw jaw = Jaw::Maxillary;
  ArchParameters parameters;   // curve.xEnd: where the base's centre line ends
  ArchBand base;
  std::vector<ToothModel> teeth;
  ReferenceMark mark;
  std::vector<Sphere> bubbles;
  std::vector<Solid> plaster;  // base first, then every crown solid (union)

  Material materialAt(Vec3 p) const;
  Box3 bounds() const;  // of everything that is not air
};

constexpr double kBaseHalfWidth = 8.0;  // mm either side of the tooth curve
constexpr double kBaseThickness = 12.0;
constexpr int kBubbleCount = 12;

// The base reaches 4 mm behind the reference mark (then ends in a half disc).
CastModel buildCast(const ArchLayout& arch, Vec2 markPosition, uint64_t seed);

}  // namespace divitor::phantom
