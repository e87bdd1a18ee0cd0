#pragma once
// The cast family: every way a lab's plaster, its box and its scan differ from the
// default phantom, each a parameter. The default CastVariation draws today's phantom
// exactly (no ridge, 12 mm flat horseshoe base, 14 teeth touching by 0.1 mm, needles set
// into the base, maxillary above); drawVariation(seed) draws every parameter at random
// within the ranges a lab meets (README, "Cast family"), so a sweep over seeds covers
// the family instead of one cast.
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace divitor::phantom {

// How the box holds a cast's needle: set into the base (the tip in air above the base
// face), or held by the box itself beside the cast (both ends in air).
enum class NeedleMount { InBase, InAir };
const char* needleMountName(NeedleMount m);  // "in-base" | "in-air"

// The base's form (README, "Cast family"): the flat horseshoe slab, the trimmed art portion
// (a back cut square to the midline and a heel cut at each back corner), or the horseshoe
// with its back edges rounded or chamfered.
enum class BaseForm { Flat, Trimmed, Rounded, Chamfered };
const char* baseFormName(BaseForm f);  // "flat" | "trimmed" | "rounded" | "chamfered"
BaseForm baseFormFromName(const std::string& name);  // throws Usage naming --base-form

struct ToothVariation {
  double mesialOverlap = 0.1;  // mm the crown overlaps its mesial neighbour: > 0 crowding, < 0 a diastema
  double rotationDeg = 0;      // about the vertical axis through the footprint centre
  double sizeZ[3] = {0, 0, 0}; // MD, VL, height in standard deviations of the size tables (|z| <= 2)
  bool worn = false;           // cusps worn flat
  int brokenCusp = -1;         // index of a missing cusp (premolars 0..1, molars 0..3), -1 none
  double tipMesiodistalDeg = 0;   // crown tipped distally (> 0) about its gum line, |deg| <= 10
  double tipBuccolingualDeg = 0;  // crown tipped buccally (> 0), |deg| <= 10
};

struct CastVariation {
  // Anatomy.
  double ridgeHeight = 0;          // mm, alveolar ridge between the base and the crowns (0..12)
  double ridgeHalfWidth = 6;       // mm either side of the tooth curve
  double palateFill = 0.6;         // maxillary: palate plaster up to this share of the ridge height
  double baseThickness = 12;       // mm (8..25)
  double baseHalfWidth = 8;        // mm either side of the tooth curve
  // Dentition.
  std::set<int> missing;           // FDI numbers not on the cast (their place stays a gap)
  std::map<int, ToothVariation> teeth;  // by FDI; absent: the default tooth
  double sizeSdMm = 0;             // one standard deviation of tooth size (0: the fixed ±0.2 mm jitter)
  std::set<int> thirdMolars;       // of 18, 28, 38, 48: present behind the second molar
  std::set<int> deciduous;         // FDI 51..85: each stands in its permanent successor's place (mixed dentition)
  BaseForm baseForm = BaseForm::Flat;
  double baseEdge = 0;             // mm: heel cut legs (trimmed), edge radius (rounded) or chamfer legs
  // Casting faults.
  int baseBubbles = 12;
  int crownBubbles = 0;
  int nodules = 0;                 // small plaster spheres stuck to the base's faces
  // The box.
  bool maxillaryBelow = false;     // the box lies the other way round: maxillary at the lower patient z
  NeedleMount needleMount = NeedleMount::InBase;
  double needleLeanDeg[2] = {0, 0};     // maxillary, mandible: lean of each needle from the box axis
  double needleLeanAzimuth[2] = {0, 0}; // degrees, direction of the lean in the occlusal plane
  bool extraMetal = false;         // a metal screw of the box beside each cast, not a mark
  // The scan's metal streak artefacts (core/phantom/metal_streaks.h): peak HU (0: none)
  // and lines per metal cross-section.
  double metalStreakHu = 0;
  int metalStreakCount = 0;

  const ToothVariation& tooth(int fdi) const;
  bool isDefault() const;
  // A canonical text of every parameter (for the UIDs), and a readable one for the operator.
  std::string canonical() const;
  std::vector<std::string> describe() const;
};

// The scan of a variety exam: voxel sizes, noise, bed tilt, matrix.
struct ScanVariation {
  int size = 256;
  double inPlane = 0.4, sliceSpacing = 0.4;  // mm
  double noiseHu = 25;
  double tiltX = 0, tiltY = 0;               // degrees
};

struct Variety {
  uint64_t seed = 0;
  CastVariation cast;
  ScanVariation scan;
};

// Every parameter drawn from the seed within the family's ranges (deterministic).
Variety drawVariety(uint64_t seed);

}  // namespace divitor::phantom
