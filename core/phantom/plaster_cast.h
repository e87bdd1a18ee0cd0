#pragma once
// One plaster cast in the occlusal frame: the horseshoe base, the alveolar ridge on it
// (with the palate on a maxillary cast; the mandible's tongue space stays open), its
// crowns standing on the ridge, its needle mark, other metal of the box, the air bubbles
// trapped in it and plaster nodules on it. Going from the crowns towards the base:
// crowns above faceZ, ridge from faceZ for ridgeHeight, base for baseThickness beyond.
// What is where:
//   metal   inside the needle or another metal part;
//   plaster inside the base, the ridge, the palate, a crown or a nodule, and not inside a bubble;
//   air     elsewhere.
#include <cstdint>
#include <optional>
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
  CastVariation variation;
  ArchBand base;
  std::optional<ArchBand> ridge;
  std::optional<EllipticColumn> palate;
  std::vector<ToothModel> teeth;
  ReferenceMark mark;
  std::vector<Solid> otherMetal;  // parts of the box that are not a mark
  std::vector<Sphere> bubbles;
  std::vector<Solid> plaster;  // base first, then ridge and palate, every crown solid, nodules (union)

  Material materialAt(Vec3 p) const;
  Box3 bounds() const;  // of everything that is not air
  double backFaceZ() const { return parameters.up > 0 ? base.zLow : base.zHigh; }
};

constexpr double kBaseHalfWidth = 8.0;  // mm either side of the tooth curve (the default cast)
constexpr double kBaseThickness = 12.0;
constexpr int kBubbleCount = 12;

// The base reaches 4 mm behind the reference mark (then ends in a half disc); the ridge
// follows the crowns from the last tooth's place on one side to the other's.
CastModel buildCast(const ArchLayout& arch, Vec2 markPosition, uint64_t seed, const CastVariation& variation = {});

}  // namespace divitor::phantom
