#include "core/phantom/tooth_shapes.h"

#include <algorithm>
#include <cmath>
#include <variant>

#include "core/phantom/random_stream.h"

namespace divitor::phantom {

namespace {

struct TypicalTooth {
  ToothType type;
  double md, vl, height;
};
// Typical plaster-cast crown sizes (mm): mesiodistal, vestibulolingual, clinical crown height.
constexpr TypicalTooth kUpper[7] = {
    {ToothType::CentralIncisor, 8.5, 7.0, 9.0}, {ToothType::LateralIncisor, 6.5, 6.0, 8.0},
    {ToothType::Canine, 7.5, 8.0, 9.0},         {ToothType::FirstPremolar, 7.0, 9.0, 7.5},
    {ToothType::SecondPremolar, 7.0, 9.0, 7.0}, {ToothType::FirstMolar, 10.0, 11.0, 6.5},
    {ToothType::SecondMolar, 9.0, 11.0, 6.0},
};
constexpr TypicalTooth kLower[7] = {
    {ToothType::CentralIncisor, 5.0, 6.0, 8.0}, {ToothType::LateralIncisor, 5.5, 6.2, 8.0},
    {ToothType::Canine, 7.0, 7.5, 9.0},         {ToothType::FirstPremolar, 7.0, 7.5, 7.5},
    {ToothType::SecondPremolar, 7.0, 8.0, 7.0}, {ToothType::FirstMolar, 11.0, 10.5, 6.5},
    {ToothType::SecondMolar, 10.5, 10.0, 6.0},
};
// Third molars, mesiodistal and buccolingual crown diameters from the table of permanent
// crown dimensions in Wheeler's Dental Anatomy, Physiology and Occlusion (Nelson & Ash,
// 9th ed., ch. 1: maxillary 8.5 / 10.0, mandibular 10.0 / 9.5 mm); the clinical crown
// heights shorter than the second molars', as they erupt last.
constexpr TypicalTooth kUpperThird{ToothType::ThirdMolar, 8.5, 10.0, 5.5};
constexpr TypicalTooth kLowerThird{ToothType::ThirdMolar, 10.0, 9.5, 5.5};
// Deciduous crowns A-E (central incisor .. second molar): mesiodistal, labio/buccolingual
// and crown length of G. V. Black's table of primary teeth as given in Wheeler's Dental
// Anatomy (Nelson & Ash, 9th ed., ch. 2, table 2-1). The molars take the molar shape.
constexpr TypicalTooth kUpperDeciduous[5] = {
    {ToothType::CentralIncisor, 6.5, 5.0, 6.0}, {ToothType::LateralIncisor, 5.1, 4.0, 5.6},
    {ToothType::Canine, 7.0, 7.0, 6.5},         {ToothType::FirstMolar, 7.3, 8.5, 5.1},
    {ToothType::SecondMolar, 8.2, 10.0, 5.7},
};
constexpr TypicalTooth kLowerDeciduous[5] = {
    {ToothType::CentralIncisor, 4.2, 4.0, 5.0}, {ToothType::LateralIncisor, 4.1, 4.0, 5.2},
    {ToothType::Canine, 5.0, 4.8, 6.0},         {ToothType::FirstMolar, 7.7, 7.0, 6.0},
    {ToothType::SecondMolar, 9.9, 8.7, 5.5},
};

constexpr double kSunk = 1.0;       // the column reaches this far into the base
constexpr double kCuspRise = 0.9;   // cusps stand this far above the cap
constexpr double kCuspHeight = 1.6; // cusps' vertical semi-axis

bool isMolar(ToothType t) { return t == ToothType::FirstMolar || t == ToothType::SecondMolar || t == ToothType::ThirdMolar; }

// Rodrigues: the rotation by angle (radians) about the unit axis k.
Mat3 rotationAbout(Vec3 k, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  Mat3 r;
  r.m = {c + t * k.x * k.x,       t * k.x * k.y - s * k.z, t * k.x * k.z + s * k.y,
         t * k.y * k.x + s * k.z, c + t * k.y * k.y,       t * k.y * k.z - s * k.x,
         t * k.z * k.x - s * k.y, t * k.z * k.y + s * k.x, c + t * k.z * k.z};
  return r;
}
bool isPremolar(ToothType t) { return t == ToothType::FirstPremolar || t == ToothType::SecondPremolar; }

}  // namespace

const char* jawName(Jaw jaw) { return jaw == Jaw::Maxillary ? "maxillary" : "mandible"; }

bool isMaxillaryFdi(int fdi) {
  const int q = fdi / 10;
  return q == 1 || q == 2 || q == 5 || q == 6;
}

bool isDeciduousFdi(int fdi) { return fdi / 10 >= 5; }

const char* toothTypeName(ToothType type, bool deciduous) {
  if (deciduous) switch (type) {
      case ToothType::CentralIncisor: return "deciduous-central-incisor";
      case ToothType::LateralIncisor: return "deciduous-lateral-incisor";
      case ToothType::Canine: return "deciduous-canine";
      case ToothType::FirstMolar: return "deciduous-first-molar";
      case ToothType::SecondMolar: return "deciduous-second-molar";
      default: break;
    }
  switch (type) {
    case ToothType::CentralIncisor: return "central-incisor";
    case ToothType::LateralIncisor: return "lateral-incisor";
    case ToothType::Canine: return "canine";
    case ToothType::FirstPremolar: return "first-premolar";
    case ToothType::SecondPremolar: return "second-premolar";
    case ToothType::FirstMolar: return "first-molar";
    case ToothType::SecondMolar: return "second-molar";
    case ToothType::ThirdMolar: return "third-molar";
  }
  return "tooth";
}

std::vector<ToothSpec> quadrantSpecs(int quadrant, uint64_t seed, const CastVariation& variation) {
  const bool upper = quadrant <= 2;
  std::vector<ToothSpec> specs;
  const int places = variation.thirdMolars.contains(quadrant * 10 + 8) ? 8 : 7;
  for (int i = 0; i < places; ++i) {
    int fdi = quadrant * 10 + i + 1;
    // A deciduous tooth stands in its permanent successor's place, unless that place is empty.
    const int primary = (quadrant + 4) * 10 + i + 1;
    const bool deciduous = i < 5 && variation.deciduous.contains(primary) && !variation.missing.contains(fdi);
    if (deciduous) fdi = primary;
    const TypicalTooth& typical = deciduous ? (upper ? kUpperDeciduous : kLowerDeciduous)[i]
                                  : i == 7  ? (upper ? kUpperThird : kLowerThird)
                                            : (upper ? kUpper : kLower)[i];
    RandomStream random(seed, "tooth-size", static_cast<uint64_t>(fdi));
    ToothSpec s{fdi, typical.type, typical.md + random.uniform(-0.2, 0.2), typical.vl + random.uniform(-0.2, 0.2),
                typical.height + random.uniform(-0.2, 0.2)};
    const ToothVariation& v = variation.tooth(fdi);
    if (variation.sizeSdMm > 0) {
      s.mesiodistal = typical.md + v.sizeZ[0] * variation.sizeSdMm;
      s.vestibulolingual = typical.vl + v.sizeZ[1] * variation.sizeSdMm;
      s.crownHeight = typical.height + v.sizeZ[2] * variation.sizeSdMm;
    }
    s.mesialOverlap = v.mesialOverlap;
    s.rotationDeg = v.rotationDeg;
    s.worn = v.worn;
    s.brokenCusp = v.brokenCusp;
    s.deciduous = deciduous;
    s.tipMesiodistalDeg = v.tipMesiodistalDeg;
    s.tipBuccolingualDeg = v.tipBuccolingualDeg;
    specs.push_back(s);
  }
  return specs;
}

ToothModel buildTooth(const ToothSpec& spec, const ToothPlacement& placement, double faceZ, double up) {
  ToothModel t;
  t.spec = spec;
  t.placement = placement;
  t.faceZ = faceZ;
  t.up = up;
  const double a = spec.mesiodistal / 2, b = spec.vestibulolingual / 2, h = spec.crownHeight;
  // A rotated crown turns its own axes: distal and buccal below are the crown's, not the arch's.
  const double turn = spec.rotationDeg * 3.141592653589793 / 180;
  const Vec2 distal{std::cos(turn) * placement.distal.x - std::sin(turn) * placement.distal.y,
                    std::sin(turn) * placement.distal.x + std::cos(turn) * placement.distal.y};
  const Vec2 buccal{std::cos(turn) * placement.buccal.x - std::sin(turn) * placement.buccal.y,
                    std::sin(turn) * placement.buccal.x + std::cos(turn) * placement.buccal.y};
  t.placement.distal = distal;
  t.placement.buccal = buccal;
  const double angle = std::atan2(distal.y, distal.x);
  // Local (u distal, v buccal, w above the face) → occlusal frame.
  auto at = [&](double u, double v, double w) {
    const Vec2 xy = placement.centre + distal * u + buccal * v;
    return Vec3{xy.x, xy.y, faceZ + up * w};
  };

  const bool cusped = isMolar(spec.type) || isPremolar(spec.type);
  const double columnTop = cusped ? 0.5 * h : (spec.type == ToothType::Canine ? 0.4 * h : 0.45 * h);
  const double capTop = cusped ? h - kCuspRise : h;
  // A tipped column reaches deeper, so its rim stays in the plaster on the side it rises.
  const double tipAngle = std::hypot(spec.tipMesiodistalDeg, spec.tipBuccolingualDeg) * 3.141592653589793 / 180;
  const double sunk = kSunk + std::max(a, b) * std::sin(std::min(tipAngle, 1.0));
  const double zA = faceZ - up * sunk, zB = faceZ + up * columnTop;
  t.solids.push_back(EllipticColumn{placement.centre, angle, a, b, std::min(zA, zB), std::max(zA, zB)});
  t.solids.push_back(Ellipsoid{at(0, 0, columnTop), angle, a, b, capTop - columnTop});
  t.tip = at(0, 0, h);

  // Worn cusps stand only a little above the cap; a broken cusp is left out (its tip then
  // is the cap's highest point under it).
  const double rise = spec.worn ? 0.25 : kCuspRise;
  int cusp = 0;
  auto addCusp = [&](double u, double v, double ra, double rb, double top) {
    top -= kCuspRise - rise;
    if (cusp++ == spec.brokenCusp) {
      const double ru = u / a, rv = v / b;
      return at(u, v, columnTop + (capTop - columnTop) * std::sqrt(std::max(0.0, 1 - ru * ru - rv * rv)));
    }
    t.solids.push_back(Ellipsoid{at(u, v, top - kCuspHeight), angle, ra, rb, kCuspHeight});
    return at(u, v, top);
  };
  if (isPremolar(spec.type)) {
    t.buccalCuspTip = addCusp(0, 0.35 * b, 0.5 * a, 0.45 * b, h);
    addCusp(0, -0.35 * b, 0.5 * a, 0.45 * b, h - 0.4);
    t.tip = *t.buccalCuspTip;
  } else if (isMolar(spec.type)) {
    t.mesiobuccalCuspTip = addCusp(-0.35 * a, 0.35 * b, 0.4 * a, 0.4 * b, h);
    addCusp(0.35 * a, 0.35 * b, 0.4 * a, 0.4 * b, h);
    addCusp(-0.35 * a, -0.35 * b, 0.4 * a, 0.4 * b, h - 0.3);
    addCusp(0.35 * a, -0.35 * b, 0.4 * a, 0.4 * b, h - 0.3);
    t.tip = *t.mesiobuccalCuspTip;
  }
  // The crown's height is its highest point above the face, after wear and breakage.
  double highest = capTop;
  for (const Solid& solid : t.solids)
    if (const auto* e = std::get_if<Ellipsoid>(&solid)) highest = std::max(highest, up * (e->centre.z - faceZ) + e->c);
  if (spec.worn || spec.brokenCusp >= 0) t.spec.crownHeight = highest;  // else exactly the spec's
  t.contactHeight = columnTop;
  t.mesialContact = at(-a, 0, columnTop);
  t.distalContact = at(a, 0, columnTop);
  t.centre = at(0, 0, h / 2);
  t.distalDirection = {distal.x, distal.y, 0};
  t.buccalDirection = {buccal.x, buccal.y, 0};
  t.crownDirection = {0, 0, up};
  if (spec.tipMesiodistalDeg != 0 || spec.tipBuccolingualDeg != 0) {
    // Tipped: the crown's top moves distally (then buccally) by the angles, about its
    // footprint centre at the gum line; every point and axis of the truth turns with it.
    const double deg = 3.141592653589793 / 180;
    const Mat3 r = rotationAbout(cross(t.crownDirection, t.buccalDirection), spec.tipBuccolingualDeg * deg) *
                   rotationAbout(cross(t.crownDirection, t.distalDirection), spec.tipMesiodistalDeg * deg);
    const Vec3 pivot{placement.centre.x, placement.centre.y, faceZ};
    auto tipped = [&](Vec3 q) { return pivot + r * (q - pivot); };
    for (Solid& solid : t.solids) solid = Posed{std::make_shared<const Solid>(solid), pivot, r};
    t.tip = tipped(t.tip);
    if (t.mesiobuccalCuspTip) t.mesiobuccalCuspTip = tipped(*t.mesiobuccalCuspTip);
    if (t.buccalCuspTip) t.buccalCuspTip = tipped(*t.buccalCuspTip);
    t.mesialContact = tipped(t.mesialContact);
    t.distalContact = tipped(t.distalContact);
    t.centre = tipped(t.centre);
    t.distalDirection = r * t.distalDirection;
    t.buccalDirection = r * t.buccalDirection;
    t.crownDirection = r * t.crownDirection;
  }
  return t;
}

}  // namespace divitor::phantom
