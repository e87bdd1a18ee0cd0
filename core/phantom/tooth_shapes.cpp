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

constexpr double kSunk = 1.0;       // the column reaches this far into the base
constexpr double kCuspRise = 0.9;   // cusps stand this far above the cap
constexpr double kCuspHeight = 1.6; // cusps' vertical semi-axis

bool isMolar(ToothType t) { return t == ToothType::FirstMolar || t == ToothType::SecondMolar; }
bool isPremolar(ToothType t) { return t == ToothType::FirstPremolar || t == ToothType::SecondPremolar; }

}  // namespace

const char* jawName(Jaw jaw) { return jaw == Jaw::Maxillary ? "maxillary" : "mandible"; }

const char* toothTypeName(ToothType type) {
  switch (type) {
    case ToothType::CentralIncisor: return "central-incisor";
    case ToothType::LateralIncisor: return "lateral-incisor";
    case ToothType::Canine: return "canine";
    case ToothType::FirstPremolar: return "first-premolar";
    case ToothType::SecondPremolar: return "second-premolar";
    case ToothType::FirstMolar: return "first-molar";
    case ToothType::SecondMolar: return "second-molar";
  }
  return "tooth";
}

std::vector<ToothSpec> quadrantSpecs(int quadrant, uint64_t seed, const CastVariation& variation) {
  const TypicalTooth* table = quadrant <= 2 ? kUpper : kLower;
  std::vector<ToothSpec> specs;
  for (int i = 0; i < 7; ++i) {
    const int fdi = quadrant * 10 + i + 1;
    RandomStream random(seed, "tooth-size", static_cast<uint64_t>(fdi));
    ToothSpec s{fdi, table[i].type, table[i].md + random.uniform(-0.2, 0.2),
                table[i].vl + random.uniform(-0.2, 0.2), table[i].height + random.uniform(-0.2, 0.2)};
    const ToothVariation& v = variation.tooth(fdi);
    if (variation.sizeSdMm > 0) {
      s.mesiodistal = table[i].md + v.sizeZ[0] * variation.sizeSdMm;
      s.vestibulolingual = table[i].vl + v.sizeZ[1] * variation.sizeSdMm;
      s.crownHeight = table[i].height + v.sizeZ[2] * variation.sizeSdMm;
    }
    s.mesialOverlap = v.mesialOverlap;
    s.rotationDeg = v.rotationDeg;
    s.worn = v.worn;
    s.brokenCusp = v.brokenCusp;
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
  const double zA = faceZ - up * kSunk, zB = faceZ + up * columnTop;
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
  return t;
}

}  // namespace divitor::phantom
