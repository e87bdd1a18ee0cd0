#include "core/phantom/cast_variation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error/error.h"
#include "core/phantom/random_stream.h"

namespace divitor::phantom {

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

const ToothVariation kDefaultTooth{};

constexpr int kQuadrants[4] = {1, 2, 3, 4};

}  // namespace

const char* needleMountName(NeedleMount m) { return m == NeedleMount::InBase ? "in-base" : "in-air"; }

const char* baseFormName(BaseForm f) {
  switch (f) {
    case BaseForm::Flat: return "flat";
    case BaseForm::Trimmed: return "trimmed";
    case BaseForm::Rounded: return "rounded";
    case BaseForm::Chamfered: return "chamfered";
  }
  return "flat";
}

BaseForm baseFormFromName(const std::string& name) {
  for (BaseForm f : {BaseForm::Flat, BaseForm::Trimmed, BaseForm::Rounded, BaseForm::Chamfered})
    if (name == baseFormName(f)) return f;
  throwUsage("option --base-form: '" + name + "' is not flat, trimmed, rounded or chamfered");
}

const ToothVariation& CastVariation::tooth(int fdi) const {
  const auto it = teeth.find(fdi);
  return it == teeth.end() ? kDefaultTooth : it->second;
}

bool CastVariation::isDefault() const { return canonical() == CastVariation{}.canonical(); }

std::string CastVariation::canonical() const {
  std::ostringstream s;
  s << "ridge=" << num(ridgeHeight) << "," << num(ridgeHalfWidth) << "," << num(palateFill) << ";base=" << num(baseThickness)
    << "," << num(baseHalfWidth) << ";sd=" << num(sizeSdMm) << ";missing=";
  for (int f : missing) s << f << ",";
  s << ";teeth=";
  for (const auto& [fdi, t] : teeth)
    s << fdi << ":" << num(t.mesialOverlap) << "," << num(t.rotationDeg) << "," << num(t.sizeZ[0]) << ","
      << num(t.sizeZ[1]) << "," << num(t.sizeZ[2]) << "," << t.worn << "," << t.brokenCusp << "/";
  s << ";faults=" << baseBubbles << "," << crownBubbles << "," << nodules << ";box=" << maxillaryBelow << ","
    << needleMountName(needleMount) << "," << num(needleLeanDeg[0]) << "," << num(needleLeanDeg[1]) << ","
    << num(needleLeanAzimuth[0]) << "," << num(needleLeanAzimuth[1]) << "," << extraMetal;
  // The later parameters add to the text only when set, so earlier casts keep their UIDs.
  std::ostringstream tips;
  for (const auto& [fdi, t] : teeth)
    if (t.tipMesiodistalDeg != 0 || t.tipBuccolingualDeg != 0)
      tips << fdi << ":" << num(t.tipMesiodistalDeg) << "," << num(t.tipBuccolingualDeg) << "/";
  if (!tips.str().empty()) s << ";tips=" << tips.str();
  if (!thirdMolars.empty() || !deciduous.empty()) {
    s << ";dentition=";
    for (int f : thirdMolars) s << f << ",";
    for (int f : deciduous) s << f << ",";
  }
  if (baseForm != BaseForm::Flat) s << ";baseform=" << baseFormName(baseForm) << "," << num(baseEdge);
  if (metalStreakHu > 0) s << ";streaks=" << num(metalStreakHu) << "," << metalStreakCount;
  return s.str();
}

std::vector<std::string> CastVariation::describe() const {
  std::vector<std::string> out;
  out.push_back("ridge " + num(ridgeHeight) + " mm (half width " + num(ridgeHalfWidth) + " mm, palate fill " +
                num(palateFill) + "), base " + num(baseThickness) + " mm (half width " + num(baseHalfWidth) + " mm)");
  std::string m = "missing teeth:";
  for (int f : missing) m += " " + std::to_string(f);
  if (missing.empty()) m += " none";
  out.push_back(m + (sizeSdMm > 0 ? ", tooth sizes drawn with SD " + num(sizeSdMm) + " mm" : ""));
  std::string gaps = "contacts (mesial overlap mm, <0 diastema):", rotations = "rotated teeth (deg):", wear = "worn/broken cusps:";
  for (const auto& [fdi, t] : teeth) {
    if (std::fabs(t.mesialOverlap - 0.1) > 0.25) gaps += " " + std::to_string(fdi) + ":" + num(t.mesialOverlap);
    if (std::fabs(t.rotationDeg) >= 5) rotations += " " + std::to_string(fdi) + ":" + num(t.rotationDeg);
    if (t.worn) wear += " " + std::to_string(fdi) + ":worn";
    if (t.brokenCusp >= 0) wear += " " + std::to_string(fdi) + ":cusp" + std::to_string(t.brokenCusp);
  }
  out.push_back(gaps);
  out.push_back(rotations);
  out.push_back(wear);
  out.push_back("bubbles " + std::to_string(baseBubbles) + " in the base, " + std::to_string(crownBubbles) +
                " in crowns, nodules " + std::to_string(nodules));
  out.push_back(std::string("box: maxillary ") + (maxillaryBelow ? "below" : "above") + ", needles " +
                needleMountName(needleMount) + ", lean " + num(needleLeanDeg[0]) + "/" + num(needleLeanDeg[1]) +
                " deg, extra metal " + (extraMetal ? "yes" : "no"));
  std::string tips = "tipped teeth (mesiodistal/buccolingual deg):";
  for (const auto& [fdi, t] : teeth)
    if (t.tipMesiodistalDeg != 0 || t.tipBuccolingualDeg != 0)
      tips += " " + std::to_string(fdi) + ":" + num(t.tipMesiodistalDeg) + "/" + num(t.tipBuccolingualDeg);
  out.push_back(tips);
  std::string dentition = "third molars:";
  for (int f : thirdMolars) dentition += " " + std::to_string(f);
  if (thirdMolars.empty()) dentition += " none";
  dentition += "; deciduous teeth:";
  for (int f : deciduous) dentition += " " + std::to_string(f);
  if (deciduous.empty()) dentition += " none";
  out.push_back(dentition);
  out.push_back(std::string("base form ") + baseFormName(baseForm) + (baseForm == BaseForm::Flat ? "" : " " + num(baseEdge) + " mm") +
                ", metal streaks " + (metalStreakHu > 0 ? num(metalStreakHu) + " HU x " + std::to_string(metalStreakCount) + " lines" : "none"));
  return out;
}

Variety drawVariety(uint64_t seed) {
  Variety v;
  v.seed = seed;
  CastVariation& c = v.cast;
  RandomStream r(seed, "variety");
  c.ridgeHeight = r.uniform() < 0.2 ? 0.0 : r.uniform(0.5, 12);
  c.ridgeHalfWidth = r.uniform(5.8, 7.0);
  c.palateFill = r.uniform(0.3, 0.9);
  c.baseThickness = r.uniform(8, 25);
  c.baseHalfWidth = c.ridgeHalfWidth + r.uniform(1.0, 4.0);
  c.sizeSdMm = 0.45;  // about the SD of permanent crown widths in published tooth-size tables
  for (int q : kQuadrants)
    for (int p = 1; p <= 7; ++p) {
      const int fdi = q * 10 + p;
      RandomStream t(seed, "variety-tooth", static_cast<uint64_t>(fdi));
      ToothVariation tv;
      const double contact = t.uniform();
      if (contact < 0.15) tv.mesialOverlap = -t.uniform(0.5, 3.0);      // diastema
      else if (contact < 0.30) tv.mesialOverlap = t.uniform(0.3, 1.5);  // crowding
      else tv.mesialOverlap = t.uniform(0.0, 0.3);
      tv.rotationDeg = t.uniform() < 0.2 ? t.uniform(-30, 30) : t.uniform(-5, 5);
      for (double& z : tv.sizeZ) z = std::clamp(t.normal(), -2.0, 2.0);
      tv.worn = p >= 4 && t.uniform() < 0.15;
      if (p >= 4 && t.uniform() < 0.05) tv.brokenCusp = static_cast<int>(t.uniform() * (p >= 6 ? 4 : 2));
      c.teeth[fdi] = tv;
      // A few missing teeth per arch, any position (7s and premolars included).
      if (t.uniform() < 0.06) c.missing.insert(fdi);
    }
  c.baseBubbles = static_cast<int>(r.uniform(4, 20));
  c.crownBubbles = static_cast<int>(r.uniform(0, 4));
  c.nodules = static_cast<int>(r.uniform(0, 5));
  c.maxillaryBelow = r.uniform() < 0.5;
  c.needleMount = r.uniform() < 0.5 ? NeedleMount::InBase : NeedleMount::InAir;
  for (int j = 0; j < 2; ++j) {
    c.needleLeanDeg[j] = r.uniform() < 0.5 ? 0.0 : r.uniform(0, 10);
    c.needleLeanAzimuth[j] = r.uniform(0, 360);
  }
  c.extraMetal = r.uniform() < 0.3;

  ScanVariation& s = v.scan;
  s.inPlane = r.uniform(0.2, 0.5);
  s.sliceSpacing = r.uniform(0.2, 1.25);
  s.size = s.inPlane * 256 >= 100 ? 256 : 512;  // the field of view must hold a cast with its needles
  s.noiseHu = r.uniform(10, 60);
  s.tiltX = r.uniform() < 0.5 ? 0.0 : r.uniform(-5, 5);
  s.tiltY = r.uniform() < 0.5 ? 0.0 : r.uniform(-5, 5);

  // Drawn after everything above, so each seed keeps the parameters it drew before these
  // existed. The base's form and the scan's metal streaks.
  const double form = r.uniform();
  c.baseForm = form < 0.4 ? BaseForm::Flat : form < 0.6 ? BaseForm::Trimmed : form < 0.8 ? BaseForm::Rounded : BaseForm::Chamfered;
  c.baseEdge = c.baseForm == BaseForm::Flat ? 0.0 : c.baseForm == BaseForm::Trimmed ? r.uniform(3, 6) : r.uniform(1, 3);
  if (r.uniform() < 0.4) {
    // Up to 150 HU: the marks are found under stronger streaks (to 1000 HU), but the
    // occlusion misses its 0.1 degree beyond about 300 HU (docs/algorithms.md, "Occlusion
    // correction"), which the family should not hide behind every other variation;
    // --metal-streaks reaches them.
    c.metalStreakHu = r.uniform(50, 150);
    c.metalStreakCount = 2 + static_cast<int>(r.uniform() * 7);  // 2..8
  }
  // Dentition: a child's mixed dentition (deciduous canines and molars, in the earliest
  // casts the incisors too, a few already exchanged), else an adult's third molars.
  const bool mixed = r.uniform() < 0.12;
  const int firstDeciduous = r.uniform() < 0.3 ? 1 : 3;
  const bool thirdMolars = !mixed && r.uniform() < 0.2;
  for (int q : kQuadrants) {
    RandomStream d(seed, "variety-dentition", static_cast<uint64_t>(q));
    for (int p = firstDeciduous; p <= 5; ++p)
      if (d.uniform() < 0.85 && mixed) c.deciduous.insert((q + 4) * 10 + p);
    if (d.uniform() < 0.75 && thirdMolars) c.thirdMolars.insert(q * 10 + 8);
  }
  // The added teeth's own variation, then every tooth's tip (a quarter of them tipped).
  std::vector<int> added(c.thirdMolars.begin(), c.thirdMolars.end());
  added.insert(added.end(), c.deciduous.begin(), c.deciduous.end());
  for (int fdi : added) {
    RandomStream t(seed, "variety-tooth-added", static_cast<uint64_t>(fdi));
    ToothVariation tv;
    tv.mesialOverlap = t.uniform(0.0, 0.3);
    tv.rotationDeg = t.uniform(-5, 5);
    for (double& z : tv.sizeZ) z = std::clamp(t.normal(), -2.0, 2.0);
    c.teeth[fdi] = tv;
  }
  for (auto& [fdi, tv] : c.teeth) {
    RandomStream t(seed, "variety-tip", static_cast<uint64_t>(fdi));
    if (t.uniform() >= 0.25) continue;
    tv.tipMesiodistalDeg = t.uniform(-10, 10);
    tv.tipBuccolingualDeg = t.uniform(-10, 10);
  }
  return v;
}

}  // namespace divitor::phantom
