#include "core/phantom/ground_truth.h"

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/error/error.h"

namespace divitor::phantom {

namespace {

using nlohmann::json;

json vec(Vec3 v) { return json::array({v.x, v.y, v.z}); }
json matrix(const RigidTransform& t) {
  const auto m = t.matrix();
  json rows = json::array();
  for (int r = 0; r < 4; ++r)
    rows.push_back(json::array({m[static_cast<size_t>(4 * r)], m[static_cast<size_t>(4 * r + 1)],
                                m[static_cast<size_t>(4 * r + 2)], m[static_cast<size_t>(4 * r + 3)]}));
  return rows;
}

const char* modeName(ExamMode m) {
  switch (m) {
    case ExamMode::SingleJaw: return "single-jaw";
    case ExamMode::Pair: return "pair";
    case ExamMode::SingleSeries: return "single-series";
  }
  return "";
}

const ToothModel* tooth(const CastModel& c, int fdi) {
  for (const ToothModel& t : c.teeth)
    if (t.spec.fdi == fdi) return &t;
  return nullptr;
}

// The canine of a quadrant, permanent or (mixed dentition) deciduous.
const ToothModel* canine(const CastModel& c, int quadrant) {
  const ToothModel* t = tooth(c, quadrant * 10 + 3);
  return t ? t : tooth(c, (quadrant + 4) * 10 + 3);
}

json toothJson(const ToothModel& t, const RigidTransform& P) {
  json j{{"fdi", t.spec.fdi},
         {"type", toothTypeName(t.spec.type, t.spec.deciduous)},
         {"mesiodistalWidth", t.spec.mesiodistal},
         {"vestibulolingualWidth", t.spec.vestibulolingual},
         {"crownHeight", t.spec.crownHeight},
         {"centre", vec(P.apply(t.centre))},
         {"centreOcclusal", vec(t.centre)},
         {"mesialContact", vec(P.apply(t.mesialContact))},
         {"distalContact", vec(P.apply(t.distalContact))},
         {"tip", vec(P.apply(t.tip))},
         {"distalDirection", vec(P.applyToVector(t.distalDirection))},
         {"buccalDirection", vec(P.applyToVector(t.buccalDirection))},
         {"crownDirection", vec(P.applyToVector(t.crownDirection))}};
  if (t.spec.tipMesiodistalDeg != 0 || t.spec.tipBuccolingualDeg != 0)
    j["tipDeg"] = {{"mesiodistal", t.spec.tipMesiodistalDeg}, {"buccolingual", t.spec.tipBuccolingualDeg}};
  if (t.mesiobuccalCuspTip) j["mesiobuccalCuspTip"] = vec(P.apply(*t.mesiobuccalCuspTip));
  if (t.buccalCuspTip) j["buccalCuspTip"] = vec(P.apply(*t.buccalCuspTip));
  return j;
}

json castJson(const PlacedCast& pc, const GroundTruthInputs& in) {
  const CastModel& c = pc.cast;
  const RigidTransform& P = pc.toPatient;
  json teeth = json::array();
  for (const ToothModel& t : c.teeth) teeth.push_back(toothJson(t, P));
  const bool upper = c.jaw == Jaw::Maxillary;
  const ToothModel *cr = canine(c, upper ? 1 : 4), *cl = canine(c, upper ? 2 : 3);
  const ToothModel *mr = tooth(c, upper ? 16 : 46), *ml = tooth(c, upper ? 26 : 36);
  // Arch widths need both teeth of the pair; a missing one leaves the width out.
  json landmarks = json::object();
  if (cr && cl) {
    landmarks["canineCuspTips"] = {{std::to_string(cr->spec.fdi), vec(P.apply(cr->tip))},
                                   {std::to_string(cl->spec.fdi), vec(P.apply(cl->tip))}};
    landmarks["interCanineWidth"] = norm(cr->tip - cl->tip);
  }
  if (mr && ml) {
    landmarks["mesiobuccalCuspTips"] = {{std::to_string(mr->spec.fdi), vec(P.apply(*mr->mesiobuccalCuspTip))},
                                        {std::to_string(ml->spec.fdi), vec(P.apply(*ml->mesiobuccalCuspTip))}};
    landmarks["interMolarWidth"] = norm(*mr->mesiobuccalCuspTip - *ml->mesiobuccalCuspTip);
  }
  json missing = json::array();
  for (int fdi : c.variation.missing)
    if (isMaxillaryFdi(fdi) == upper) missing.push_back(fdi);
  json bubbles = json::array();
  for (const Sphere& b : c.bubbles) bubbles.push_back({{"centre", vec(P.apply(b.centre))}, {"radius", b.radius}});
  const Cylinder& n = c.mark.needle;
  const Vec3 far = n.base;
  json otherMetal = json::array();
  for (const Solid& m : c.otherMetal) {
    const Box3 b = box(m);
    otherMetal.push_back({{"centre", vec(P.apply((b.lo + b.hi) * 0.5))}});
  }
  const ArchParameters& a = c.parameters;
  json j{{"jaw", jawName(c.jaw)},
         {"occlusalToPatient", matrix(P)},
         {"arch",
          {{"curve", "y = y0 + c*x^2 (occlusal frame, tooth footprint centres)"},
           {"y0", a.curve.y0},
           {"c", a.curve.c},
           {"baseCentreLineXEnd", a.curve.xEnd},
           {"baseHalfWidth", c.base.halfWidth},
           {"baseZOcclusal", json::array({c.base.zLow, c.base.zHigh})},
           {"ridgeHeight", c.variation.ridgeHeight},
           {"ridgeHalfWidth", c.ridge ? c.ridge->halfWidth : 0.0},
           {"palate", c.palate.has_value()},
           {"faceZOcclusal", a.faceZ},
           {"crownDirectionOcclusal", a.up},
           {"contactOverlap", a.contactOverlap}}},
         {"teeth", teeth},
         {"missingTeeth", missing},
         {"landmarks", landmarks},
         {"referenceMark",
          {{"tip", vec(P.apply(c.mark.tip))},
           {"tipOcclusal", vec(c.mark.tip)},
           {"end", vec(P.apply(far))},
           {"toTip", vec(P.applyToVector(c.mark.toTip))},
           {"radius", n.radius},
           {"mount", needleMountName(c.variation.needleMount)},
           {"hu", in.hu.metal}}},
         {"otherMetal", otherMetal},
         {"bubbles", bubbles}};
  if (c.variation.baseForm != BaseForm::Flat) {  // only then, so the classic truth keeps its bytes
    j["arch"]["baseForm"] = baseFormName(c.variation.baseForm);
    j["arch"]["baseEdge"] = c.variation.baseEdge;
  }
  if (auto it = in.trueSurfaceFile.find(c.jaw); it != in.trueSurfaceFile.end()) j["trueSurface"] = it->second;
  if (auto it = in.trueSurfacePoints.find(c.jaw); it != in.trueSurfacePoints.end()) j["trueSurfacePoints"] = it->second;
  return j;
}

// NaN when a tooth of the sum is missing (Bolton needs all of them).
double sumWidths(const CastModel& c, std::initializer_list<int> positions) {
  double s = 0;
  const int q1 = c.jaw == Jaw::Maxillary ? 1 : 4, q2 = c.jaw == Jaw::Maxillary ? 2 : 3;
  for (int p : positions) {
    const ToothModel *a = tooth(c, q1 * 10 + p), *b = tooth(c, q2 * 10 + p);
    if (!a || !b) return std::nan("");
    s += a->spec.mesiodistal + b->spec.mesiodistal;
  }
  return s;
}

json occlusionJson(const ExamLayout& l) {
  const PlacedCast *up = l.cast(Jaw::Maxillary), *low = l.cast(Jaw::Mandible);
  const Vec3 markVector = up->toPatient.apply(up->cast.mark.tip) - low->toPatient.apply(low->cast.mark.tip);
  // Scanned mandible → in occlusion with the scanned maxillary (patient frame).
  const RigidTransform toOcclusion = up->toPatient * low->toPatient.inverse();
  // The bed-slope correction: rotate the box's axis onto patient z (about the origin).
  // The box turned over: the slope correction is (Rt·F)ᵀ, which sets the maxillary above.
  const RigidTransform slope{(l.tilt.rotation * l.flip.rotation).transposed(), {}};
  const double overall = sumWidths(low->cast, {1, 2, 3, 4, 5, 6}) / sumWidths(up->cast, {1, 2, 3, 4, 5, 6});
  const double anterior = sumWidths(low->cast, {1, 2, 3}) / sumWidths(up->cast, {1, 2, 3});
  json bolton = json::object();
  if (std::isfinite(overall)) bolton["boltonOverallPercent"] = 100 * overall;
  if (std::isfinite(anterior)) bolton["boltonAnteriorPercent"] = 100 * anterior;
  json out{{"occlusalDistance", l.options.gap},
          {"markVectorMaxillaryMinusMandible", vec(markVector)},
          {"mandibleToOcclusion", matrix(toOcclusion)},
          {"maxillaryBedSlopeCorrection", matrix(slope)},
          {"mandibleToCorrectedOcclusion", matrix(slope * toOcclusion)},
          {"maxillaryBelow", l.options.variation.maxillaryBelow}};
  out.update(bolton);
  return out;
}

}  // namespace

std::string groundTruthJson(const GroundTruthInputs& in) {
  const ExamLayout& l = *in.layout;
  const ExamOptions& o = l.options;
  json series = json::array();
  for (const SeriesPlan& s : l.series) {
    json jaws = json::array();
    for (Jaw j : s.jaws) jaws.push_back(jawName(j));
    series.push_back({{"folder", s.folder},
                      {"description", s.description},
                      {"arch", s.arch},
                      {"casts", jaws},
                      {"seriesInstanceUid", s.seriesUid},
                      {"seriesNumber", s.number},
                      {"size", json::array({s.grid.size[0], s.grid.size[1], s.grid.size[2]})},
                      {"spacing", json::array({s.grid.spacing, s.grid.spacing, s.grid.dz()})},
                      {"origin", vec(s.grid.origin)},
                      {"rowDirection", json::array({1, 0, 0})},
                      {"columnDirection", json::array({0, 1, 0})},
                      {"sliceDirection", json::array({0, 0, 1})},
                      {"coversCasts", s.coversCasts},
                      {"encoding", in.encoding},
                      {"transferSyntaxUid", in.encodingUid}});
  }
  json casts = json::array();
  for (const PlacedCast& pc : l.casts) casts.push_back(castJson(pc, in));
  json root{
      {"format", "divitor-phantom-ground-truth"},
      {"version", 1},
      {"seed", o.seed},
      {"mode", modeName(o.mode)},
      {"units", "mm, degrees, HU"},
      {"frames",
       {{"patient", "DICOM LPS of the written series (x patient left, y posterior, z superior); all positions unless "
                    "the key ends in Occlusal"},
        {"occlusal", "both casts in occlusion: occlusal plane z = 0, maxillary above, needle tips coincide at z = 0; "
                     "axes as patient with no tilt"},
        {"occlusalToPatient", "p_patient = Rt*(p_occlusal + d - boxCentreOcclusal) + (shiftX, shiftY, tableZ); d = 0 "
                              "for the maxillary, (0, 0, -gap) for the mandible when both are scanned; Rt = Ry(tiltY)*Rx(tiltX)"},
        {"matrices", "4x4 row-major, acting on column vectors (x, y, z, 1)"}}},
      {"placement",
       {{"tiltXDeg", o.tiltX},
        {"tiltYDeg", o.tiltY},
        {"tiltRotation", json::array({json::array({l.tilt.rotation(0, 0), l.tilt.rotation(0, 1), l.tilt.rotation(0, 2)}),
                                      json::array({l.tilt.rotation(1, 0), l.tilt.rotation(1, 1), l.tilt.rotation(1, 2)}),
                                      json::array({l.tilt.rotation(2, 0), l.tilt.rotation(2, 1), l.tilt.rotation(2, 2)})})},
        {"shift", json::array({o.shiftX, o.shiftY})},
        {"gap", o.mode == ExamMode::SingleJaw ? 0.0 : o.gap},
        {"tableZ", kTableZ},
        {"boxCentreOcclusal", vec(l.boxCentre)}}},
      {"hu",
       {{"air", in.hu.air},
        {"plaster", in.hu.plaster},
        {"metal", in.hu.metal},
        {"threshold", in.hu.threshold()},
        {"noiseSigma", in.noiseSigma},
        {"rescaleSlope", 1},
        {"rescaleIntercept", -1024},
        {"bitsStored", 12},
        {"range", json::array({-1024, 3071})}}},
      {"trueSurfaceSpacing", in.surfaceSpacing},
      {"trueSurfaceIncludesBubbles", false},
      {"trueSurfaceIncludesNeedles", true},
      {"patientId", l.patientId},
      {"accessionNumber", l.accessionNumber},
      {"studyInstanceUid", l.studyUid},
      {"frameOfReferenceUid", l.frameOfReferenceUid},
      {"series", series},
      {"casts", casts}};
  if (!o.variation.isDefault()) {
    json v = json::array();
    for (const std::string& line : o.variation.describe()) v.push_back(line);
    root["variation"] = v;
  }
  if (l.cast(Jaw::Maxillary) && l.cast(Jaw::Mandible)) root["occlusion"] = occlusionJson(l);
  return root.dump(2) + "\n";
}

void writeGroundTruth(const std::filesystem::path& path, const GroundTruthInputs& inputs) {
  const std::string text = groundTruthJson(inputs);
  auto tmp = path;
  tmp.replace_filename("." + path.filename().string() + ".tmp");
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) throwIo(tmp.string(), "cannot create");
    f << text;
    if (!f.flush()) throwIo(tmp.string(), "cannot write");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throwIo(path.string(), "cannot rename the temporary file into place");
}

}  // namespace divitor::phantom
