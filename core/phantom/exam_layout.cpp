#include "core/phantom/exam_layout.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error/error.h"
#include "core/phantom/needles.h"
#include "core/phantom/random_stream.h"

namespace divitor::phantom {

namespace {

Box3 transformedBox(const Box3& b, const RigidTransform& t) {
  Box3 out{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p{corner & 1 ? b.hi.x : b.lo.x, corner & 2 ? b.hi.y : b.lo.y, corner & 4 ? b.hi.z : b.lo.z};
    const Vec3 q = t.apply(p);
    out.extend({q, q});
  }
  return out;
}

void requireRange(bool ok, const std::string& option, const std::string& value, const std::string& range) {
  if (!ok) throwUsage("option --" + option + ": " + value + " is out of range (" + range + ")");
}

std::string text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

void ExamOptions::validate() const {
  requireRange(size == 256 || size == 512, "size", std::to_string(size), "256 or 512");
  requireRange(slices >= 0 && slices <= 2000, "slices", std::to_string(slices), "1..2000");
  requireRange(spacing >= 0 && spacing <= 2 && std::isfinite(spacing), "spacing", text(spacing), "0 < MM <= 2");
  requireRange(std::fabs(tiltX) <= 10, "tilt-x", text(tiltX), "-10..10 degrees");
  requireRange(std::fabs(tiltY) <= 10, "tilt-y", text(tiltY), "-10..10 degrees");
  requireRange(std::fabs(shiftX) <= 50, "shift-x", text(shiftX), "-50..50 mm");
  requireRange(std::fabs(shiftY) <= 50, "shift-y", text(shiftY), "-50..50 mm");
  requireRange(gap >= 2 && gap <= 100, "gap", text(gap), "2..100 mm");
  requireRange(sliceSpacing >= 0 && sliceSpacing <= 2 && std::isfinite(sliceSpacing), "slice-spacing", text(sliceSpacing),
               "0 < MM <= 2");
  const CastVariation& v = variation;
  requireRange(v.ridgeHeight >= 0 && v.ridgeHeight <= 12, "ridge", text(v.ridgeHeight), "0..12 mm");
  requireRange(v.baseThickness >= 8 && v.baseThickness <= 25, "base", text(v.baseThickness), "8..25 mm");
  requireRange(v.ridgeHalfWidth >= 3 && v.ridgeHalfWidth <= 10, "ridge-half-width", text(v.ridgeHalfWidth), "3..10 mm");
  requireRange(v.baseHalfWidth >= v.ridgeHalfWidth && v.baseHalfWidth <= 14, "base-half-width", text(v.baseHalfWidth),
               "ridge half width..14 mm");
  for (double lean : v.needleLeanDeg) requireRange(lean >= 0 && lean <= 10, "needle-lean", text(lean), "0..10 degrees");
  for (int fdi : v.missing)
    requireRange((fdi % 10 >= 1 && fdi % 10 <= 8 && fdi / 10 >= 1 && fdi / 10 <= 4) ||
                     (fdi % 10 >= 1 && fdi % 10 <= 5 && fdi / 10 >= 5 && fdi / 10 <= 8),
                 "missing", std::to_string(fdi), "FDI 11..18, 21..28, 31..38, 41..48, 51..55, 61..65, 71..75, 81..85");
  for (int fdi : v.thirdMolars)
    requireRange(fdi % 10 == 8 && fdi / 10 >= 1 && fdi / 10 <= 4, "third-molars", std::to_string(fdi), "18, 28, 38, 48");
  for (int fdi : v.deciduous)
    requireRange(fdi % 10 >= 1 && fdi % 10 <= 5 && fdi / 10 >= 5 && fdi / 10 <= 8, "deciduous", std::to_string(fdi),
                 "FDI 51..55, 61..65, 71..75, 81..85");
  for (const auto& [fdi, t] : v.teeth)
    requireRange(std::fabs(t.tipMesiodistalDeg) <= 10 && std::fabs(t.tipBuccolingualDeg) <= 10, "tip",
                 text(t.tipMesiodistalDeg) + "/" + text(t.tipBuccolingualDeg), "-10..10 degrees");
  // Trimmed: heel cuts up to 6 mm stay clear of the last crowns and the mark (README,
  // "Cast family"); a rounded or chamfered back edge of up to 3 mm stays within the
  // base's half width (>= 3) and half its thickness (>= 8).
  if (v.baseForm == BaseForm::Trimmed)
    requireRange(v.baseEdge >= 1 && v.baseEdge <= 6, "base-edge", text(v.baseEdge), "1..6 mm for a trimmed base");
  else if (v.baseForm != BaseForm::Flat)
    requireRange(v.baseEdge >= 0.5 && v.baseEdge <= 3, "base-edge", text(v.baseEdge), "0.5..3 mm rounded or chamfered");
  requireRange(v.metalStreakHu >= 0 && v.metalStreakHu <= 1500, "metal-streaks", text(v.metalStreakHu), "0..1500 HU");
  requireRange(v.metalStreakCount >= 0 && v.metalStreakCount <= 16, "streak-count", std::to_string(v.metalStreakCount), "0..16");
}

std::string ExamOptions::canonical() const {
  std::ostringstream s;
  s << "mode=" << static_cast<int>(mode) << ";jaw=" << jawName(jaw) << ";size=" << size << ";slices=" << slices
    << ";spacing=" << text(effectiveSpacing()) << ";tilt=" << text(tiltX) << "," << text(tiltY)
    << ";shift=" << text(shiftX) << "," << text(shiftY) << ";gap=" << text(gap);
  // Only a varied cast or scan adds to the text, so the classic phantom keeps its UIDs.
  if (sliceSpacing > 0) s << ";slice-spacing=" << text(sliceSpacing);
  if (!variation.isDefault()) s << ";variation=" << variation.canonical();
  return s.str();
}

const PlacedCast* ExamLayout::cast(Jaw jaw) const {
  for (const PlacedCast& c : casts)
    if (c.cast.jaw == jaw) return &c;
  return nullptr;
}

std::string phantomUid(uint64_t seed, const std::string& canonicalOptions, const std::string& role) {
  RandomStream a(seed, canonicalOptions + "|" + role, 1), b(seed, canonicalOptions + "|" + role, 2);
  const uint64_t high = a.next() | 1ULL << 62;  // no leading zero, and 20 digits at most
  const uint64_t low = b.next() % 10000000000000000000ULL;
  char buf[64];
  std::snprintf(buf, sizeof buf, "2.25.%llu%019llu", static_cast<unsigned long long>(high),
                static_cast<unsigned long long>(low));
  return buf;
}

ExamOptions varietyExam(const Variety& v) {
  ExamOptions e;
  e.mode = ExamMode::Pair;
  e.variation = v.cast;
  e.size = v.scan.size;
  e.spacing = v.scan.inPlane;
  e.sliceSpacing = v.scan.sliceSpacing;
  e.tiltX = v.scan.tiltX;
  e.tiltY = v.scan.tiltY;
  e.seed = v.seed;
  return e;
}

ExamLayout layoutExam(const ExamOptions& options) {
  ExamLayout layout;
  layout.options = options;
  layout.tilt = RigidTransform::tilt(options.tiltX, options.tiltY);
  if (options.variation.maxillaryBelow) layout.flip.rotation.m = {-1, 0, 0, 0, 1, 0, 0, 0, -1};
  const CastVariation& variation = options.variation;
  const ArchLayout upper = layArch(Jaw::Maxillary, options.seed, variation),
                   lower = layArch(Jaw::Mandible, options.seed, variation);
  const Vec2 mark = referenceMarkPosition(upper, lower, variation);

  std::vector<Jaw> jaws;
  if (options.mode == ExamMode::SingleJaw) jaws = {options.jaw};
  else jaws = {Jaw::Maxillary, Jaw::Mandible};
  const bool pulledApart = options.mode != ExamMode::SingleJaw;

  // Box centre c over the casts as scanned (mandible pulled down by the gap).
  Box3 all{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  std::vector<std::pair<CastModel, Vec3>> models;
  for (Jaw jaw : jaws) {
    CastModel m = buildCast(jaw == Jaw::Maxillary ? upper : lower, mark, options.seed, variation);
    const Vec3 d{0, 0, jaw == Jaw::Mandible && pulledApart ? -options.gap : 0};
    all.extend(transformedBox(m.bounds(), RigidTransform::translationBy(d)));
    models.emplace_back(std::move(m), d);
  }
  layout.boxCentre = (all.lo + all.hi) * 0.5;
  const Vec3 table{options.shiftX, options.shiftY, kTableZ};
  for (auto& [model, d] : models) {
    const RigidTransform toPatient = RigidTransform::translationBy(table) * layout.tilt * layout.flip *
                                     RigidTransform::translationBy(d - layout.boxCentre);
    layout.casts.push_back({std::move(model), toPatient});
  }

  // Field of view centred on the unshifted box: every cast must fit in-plane.
  const int n = options.size;
  const double h = options.effectiveSpacing(), hz = options.effectiveSliceSpacing();
  const double half = (n - 1) * h / 2;
  for (const PlacedCast& pc : layout.casts) {
    const Box3 b = transformedBox(pc.cast.bounds(), pc.toPatient);
    if (b.lo.x < -half || b.hi.x > half || b.lo.y < -half || b.hi.y > half)
      throwUsage("the " + std::string(jawName(pc.cast.jaw)) + " cast (" + text(b.hi.x - b.lo.x) + " x " +
                 text(b.hi.y - b.lo.y) + " mm at shift " + text(options.shiftX) + ", " + text(options.shiftY) +
                 ") does not fit the " + text(2 * half) + " mm field of view: use a larger --spacing or a smaller shift");
  }

  const std::string canon = options.canonical();
  layout.studyUid = phantomUid(options.seed, canon, "study");
  layout.frameOfReferenceUid = phantomUid(options.seed, canon, "frame-of-reference");
  layout.patientId = "PHANTOM-" + std::to_string(options.seed);
  layout.accessionNumber = "PH" + std::to_string(options.seed % 100000000000000ULL);

  std::vector<SeriesPlan> plans;
  if (options.mode == ExamMode::SingleSeries) {
    plans.push_back({"both", "Both jaws", "both", {Jaw::Maxillary, Jaw::Mandible}, 1, {}, true, {}});
  } else {
    int number = 1;
    for (Jaw jaw : jaws)
      plans.push_back({jawName(jaw), jaw == Jaw::Maxillary ? "Maxillary" : "Mandible", jawName(jaw), {jaw}, number++,
                       {}, true, {}});
  }
  for (SeriesPlan& plan : plans) {
    double zLo = INFINITY, zHi = -INFINITY;
    for (Jaw jaw : plan.jaws) {
      const Box3 b = transformedBox(layout.cast(jaw)->cast.bounds(), layout.cast(jaw)->toPatient);
      zLo = std::min(zLo, b.lo.z);
      zHi = std::max(zHi, b.hi.z);
    }
    const double margin = std::max(1.0, hz);
    const int needed = static_cast<int>(std::ceil((zHi - zLo + 2 * margin) / hz)) + 1;
    const int slices = options.slices > 0 ? options.slices : needed;
    plan.coversCasts = slices >= static_cast<int>(std::ceil((zHi - zLo) / hz)) + 1;
    const double zCentre = (zLo + zHi) / 2;
    plan.grid.size = {n, n, slices};
    plan.grid.spacing = h;
    plan.grid.sliceSpacing = options.sliceSpacing > 0 ? hz : 0;
    // Slice positions on a multiple of the spacing: neighbouring series share one lattice.
    plan.grid.origin = {-half, -half, std::round((zCentre - (slices - 1) * hz / 2) / hz) * hz};
    plan.seriesUid = phantomUid(options.seed, canon, "series:" + plan.folder);
    layout.series.push_back(std::move(plan));
  }
  return layout;
}

}  // namespace divitor::phantom
