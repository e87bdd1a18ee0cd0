#pragma once
// The teeth of a phantom arch (FDI ISO 3950: 11–17, 21–27 upper; 31–37, 41–47 lower; with
// the cast family also third molars 18, 28, 38, 48 and deciduous teeth 51–55, 61–65, 71–75,
// 81–85 in place of permanent ones) and the analytic crown of each, in the occlusal frame.
//
// A crown stands on the base's face: a vertical elliptic column (mesiodistal semi-axis
// a, vestibulolingual b) sunk 1 mm into the base, capped by a half-ellipsoid of the
// same footprint; canines end in the cap's apex, premolars carry a buccal and a lingual
// cusp, molars four cusps (small ellipsoids, inside the footprint). So the crown's
// footprint is exactly the ellipse: mesiodistal width 2a, vestibulolingual width 2b.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/vec.h"
#include "core/phantom/cast_variation.h"
#include "core/phantom/solid_primitives.h"

namespace divitor::phantom {

enum class Jaw { Maxillary, Mandible };
const char* jawName(Jaw jaw);  // "maxillary" | "mandible"

enum class ToothType { CentralIncisor, LateralIncisor, Canine, FirstPremolar, SecondPremolar, FirstMolar, SecondMolar, ThirdMolar };
// Deciduous teeth take the shape of the type at their place's analogue: incisors and
// canines as such, the first and second deciduous molars as (four-cusped) molars.
const char* toothTypeName(ToothType type, bool deciduous = false);  // "canine", "deciduous-first-molar", ...

// FDI quadrant helpers: 1, 2, 5, 6 are maxillary; 5–8 deciduous.
bool isMaxillaryFdi(int fdi);
bool isDeciduousFdi(int fdi);

struct ToothSpec {
  int fdi = 0;
  ToothType type = ToothType::CentralIncisor;
  double mesiodistal = 0, vestibulolingual = 0, crownHeight = 0;  // mm
  double mesialOverlap = 0.1;  // with the mesial neighbour along the line of centres (< 0: a gap)
  double rotationDeg = 0;      // the crown turned about its vertical axis
  bool worn = false;           // cusps worn flat
  int brokenCusp = -1;         // the cusp left out, -1 none
  bool deciduous = false;      // a primary tooth (FDI 51..85)
  double tipMesiodistalDeg = 0, tipBuccolingualDeg = 0;  // crown tipped distally / buccally about the gum line
};

// Quadrant's teeth from the central incisor to the second molar (the third molar too when
// the variation has it; deciduous teeth in place of the permanent ones it lists), typical sizes jittered by
// up to ±0.2 mm from the seed (each tooth its own stream, so left and right differ), or,
// with variation.sizeSdMm > 0, drawn at the variation's z-scores of that SD.
// quadrant: 1, 2 (maxillary) or 3, 4 (mandible).
std::vector<ToothSpec> quadrantSpecs(int quadrant, uint64_t seed, const CastVariation& variation = {});

// Where a tooth stands: footprint centre on the arch curve, unit directions in the
// occlusal plane (distal along the arch, buccal away from the arch's inside).
struct ToothPlacement {
  Vec2 centre, distal, buccal;
};

struct ToothModel {
  ToothSpec spec;
  ToothPlacement placement;
  double faceZ = 0;    // z of the base face the crown stands on (occlusal frame)
  double up = 1;       // +1: crown rises along +z (mandible), -1: along -z (maxillary)
  std::vector<Solid> solids;
  Vec3 tip;                               // the crown's highest point: canine cusp tip, incisal point, ...
  std::optional<Vec3> mesiobuccalCuspTip;  // first and second molars
  std::optional<Vec3> buccalCuspTip;       // premolars
  Vec3 mesialContact, distalContact;       // extreme points of the footprint along the arch, at contact height
  Vec3 centre;                             // footprint centre at half crown height
  double contactHeight = 0;                // above the face
  Vec3 distalDirection, buccalDirection, crownDirection;  // the crown's own axes (tipped with it)
};

// Pre: placement directions are unit and perpendicular.
ToothModel buildTooth(const ToothSpec& spec, const ToothPlacement& placement, double faceZ, double up);

}  // namespace divitor::phantom
