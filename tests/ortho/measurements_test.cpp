// Measurements on oracle phantom teeth (measurement_fixture.h) against the phantom's
// analytic ground truth (the values ground-truth.json reports): widths, crown heights,
// cusp-tip widths and arch length within 0.3 mm, Bolton ratios within 1 %, and absent
// values where a tooth is missing. The analytic truth is taken parallel to the phantom's
// base (its crowns stand upright on it), so those comparisons measure in the gum-line
// frame; the cusp-tip frame is checked against the plane through the truth's own tips
// (the real crowns' truth is in that frame: crown_phantom_pipeline_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/error/error.h"
#include "core/geometry/plane_fit.h"
#include "core/ortho/measurements.h"
#include "core/ortho/measurements_xml.h"
#include "tests/ortho/measurement_fixture.h"

namespace divitor::ortho {
namespace {

using phantom::ExamMode;
using phantom::Jaw;
using testing::OracleArch;

constexpr double kTolerance = 0.3;  // mm, the measurement goal (docs/algorithms.md)

batch::Arch archOf(Jaw j) { return j == Jaw::Maxillary ? batch::Arch::Maxillary : batch::Arch::Mandible; }

// The frame the analytic truth is in: parallel to the phantom's base.
MeasureOptions gumLine() {
  MeasureOptions o;
  o.frame = MeasureFrame::GumLine;
  return o;
}

ArchMeasurements measureInPhantomFrame(const std::vector<ToothMesh>& teeth, batch::Arch arch) {
  return measureArch(teeth, arch, gumLine());
}

// The least-squares plane's normal through the truth's tips (README "Measurements", Frame:
// incisal points and canine tips, premolars' buccal, molars' mesiobuccal cusp tips), patient frame.
Vec3 truthCuspNormal(const OracleArch& a, const std::vector<int>& missing = {}) {
  std::vector<Vec3> tips;
  for (const phantom::ToothModel& t : a.truth) {
    if (std::find(missing.begin(), missing.end(), t.spec.fdi) != missing.end()) continue;
    const int p = t.spec.fdi % 10;
    tips.push_back(a.patient(p >= 6 ? *t.mesiobuccalCuspTip : p >= 4 ? *t.buccalCuspTip : t.tip));
  }
  const std::optional<FittedPlane> plane = fitPlane(tips, 2.0);
  EXPECT_TRUE(plane);
  return plane ? plane->normal : Vec3{};
}

Vec3 inPlane(Vec3 v, Vec3 n) { return v - n * dot(v, n); }

double angleDeg(Vec3 a, Vec3 b) {
  return std::acos(std::clamp(dot(normalized(a), normalized(b)), -1.0, 1.0)) * 180 / std::numbers::pi;
}

// The arch length the phantom's own contact points give (README: arch length): contacts
// between neighbours as the midpoints of their contact points, a missing tooth's space
// bridged from one neighbour's contact point to the other's.
double trueArchLength(const OracleArch& a, const std::vector<int>& missing = {}) {
  const int qr = a.jaw == Jaw::Maxillary ? 1 : 4, ql = a.jaw == Jaw::Maxillary ? 2 : 3;
  auto present = [&](int fdi) { return std::find(missing.begin(), missing.end(), fdi) == missing.end(); };
  std::vector<int> chain;
  for (int p = 6; p >= 1; --p)
    if (present(qr * 10 + p)) chain.push_back(qr * 10 + p);
  for (int p = 1; p <= 6; ++p)
    if (present(ql * 10 + p)) chain.push_back(ql * 10 + p);
  // Contact points facing the next and the previous tooth along the chain.
  auto next = [&](int fdi) { return a.patient(fdi / 10 == qr ? a.tooth(fdi).mesialContact : a.tooth(fdi).distalContact); };
  auto previous = [&](int fdi) { return a.patient(fdi / 10 == qr ? a.tooth(fdi).distalContact : a.tooth(fdi).mesialContact); };
  std::vector<Vec3> pts;
  for (size_t i = 0; i + 1 < chain.size(); ++i) {
    const int f = chain[i], g = chain[i + 1];
    const bool adjacent = f / 10 == g / 10 ? std::abs(f - g) == 1 : (f % 10 == 1 && g % 10 == 1);
    if (adjacent) {
      pts.push_back((next(f) + previous(g)) / 2.0);
    } else {
      pts.push_back(next(f));
      pts.push_back(previous(g));
    }
  }
  double length = 0;
  for (size_t i = 0; i + 1 < pts.size(); ++i) length += norm(inPlane(pts[i + 1] - pts[i], a.crownDirection()));
  return length;
}

struct Errors {
  double md = 0, vl = 0, height = 0, contact = 0, centre = 0;
};

// Every per-tooth value and landmark against the truth; returns the largest errors.
Errors checkTeeth(const ArchMeasurements& m, const OracleArch& a) {
  Errors e;
  const Vec3 n = a.crownDirection();
  EXPECT_EQ(m.teeth.size(), a.truth.size());
  for (const phantom::ToothModel& t : a.truth) {
    const int fdi = t.spec.fdi;
    SCOPED_TRACE("tooth " + std::to_string(fdi));
    const Measurement* md = m.find("mesiodistal-width", fdi);
    const Measurement* vl = m.find("vestibulolingual-width", fdi);
    const Measurement* ch = m.find("crown-height", fdi);
    const ToothLandmarks* lm = m.tooth(fdi);
    if (!md || !vl || !ch || !lm || !md->value || !vl->value || !ch->value) {
      ADD_FAILURE() << "values missing";
      continue;
    }
    EXPECT_NEAR(*md->value, t.spec.mesiodistal, kTolerance);
    EXPECT_NEAR(*vl->value, t.spec.vestibulolingual, kTolerance);
    EXPECT_NEAR(*ch->value, t.spec.crownHeight, kTolerance);
    e.md = std::max(e.md, std::fabs(*md->value - t.spec.mesiodistal));
    e.vl = std::max(e.vl, std::fabs(*vl->value - t.spec.vestibulolingual));
    e.height = std::max(e.height, std::fabs(*ch->value - t.spec.crownHeight));
    // The contact points lie on the truth's vertical contact lines (their heights are free).
    const double dm = norm(inPlane(lm->mesialContact - a.patient(t.mesialContact), n));
    const double dd = norm(inPlane(lm->distalContact - a.patient(t.distalContact), n));
    EXPECT_LT(dm, kTolerance);
    EXPECT_LT(dd, kTolerance);
    e.contact = std::max({e.contact, dm, dd});
    const double dc = norm(lm->centre - a.patient(t.centre));
    EXPECT_LT(dc, kTolerance);
    e.centre = std::max(e.centre, dc);
    EXPECT_LT(angleDeg(lm->directions.distal, a.toPatient.applyToVector({t.placement.distal.x, t.placement.distal.y, 0})), 3.0);
    EXPECT_LT(angleDeg(lm->directions.buccal, a.toPatient.applyToVector({t.placement.buccal.x, t.placement.buccal.y, 0})), 3.0);
  }
  return e;
}

void checkArchValues(const ArchMeasurements& m, const OracleArch& a) {
  const bool upper = a.jaw == Jaw::Maxillary;
  const int cr = upper ? 13 : 43, cl = upper ? 23 : 33, mr = upper ? 16 : 46, ml = upper ? 26 : 36;
  const Measurement* icw = m.find("inter-canine-width");
  const Measurement* imw = m.find("inter-molar-width");
  const Measurement* al = m.find("arch-length");
  ASSERT_TRUE(icw && imw && al);
  ASSERT_TRUE(icw->value && imw->value && al->value) << icw->absentReason << imw->absentReason << al->absentReason;
  const Vec3 tr = a.patient(a.tooth(cr).tip), tl = a.patient(a.tooth(cl).tip);
  const Vec3 mbr = a.patient(*a.tooth(mr).mesiobuccalCuspTip), mbl = a.patient(*a.tooth(ml).mesiobuccalCuspTip);
  EXPECT_NEAR(*icw->value, norm(tr - tl), kTolerance);
  EXPECT_NEAR(*imw->value, norm(mbr - mbl), kTolerance);
  ASSERT_EQ(icw->landmarks.size(), 2u);
  ASSERT_EQ(imw->landmarks.size(), 2u);
  EXPECT_EQ(icw->landmarks[0].fdi, cr);
  EXPECT_LT(norm(icw->landmarks[0].position - tr), kTolerance);
  EXPECT_LT(norm(icw->landmarks[1].position - tl), kTolerance);
  EXPECT_EQ(imw->landmarks[1].fdi, ml);
  EXPECT_LT(norm(imw->landmarks[0].position - mbr), kTolerance);
  EXPECT_LT(norm(imw->landmarks[1].position - mbl), kTolerance);
  EXPECT_NEAR(*al->value, trueArchLength(a), kTolerance);
  EXPECT_EQ(al->landmarks.size(), 11u);  // the 11 contacts from 16|15 to 25|26
  std::printf("%s: inter-canine %.3f (truth %.3f), inter-molar %.3f (truth %.3f), arch length %.3f (truth %.3f)\n",
              upper ? "maxillary" : "mandible", *icw->value, norm(tr - tl), *imw->value, norm(mbr - mbl), *al->value,
              trueArchLength(a));
}

void checkArch(Jaw jaw, double tiltX, double tiltY, bool giveAxis,
               testing::OracleMesh kind = testing::OracleMesh::Analytic) {
  const OracleArch a = testing::oracleArch(testing::phantomLayout(ExamMode::SingleJaw, jaw, tiltX, tiltY), jaw, 0.2, kind);
  MeasureOptions o = gumLine();
  if (giveAxis) o.occlusalAxis = -a.crownDirection();  // either sign will do
  // CPU time, printed below (speed is for bench/, not for an assertion that a sanitizer
  // build or a loaded machine fails).
  const std::clock_t start = std::clock();
  const ArchMeasurements m = measureArch(a.teeth, archOf(jaw), o);
  const double seconds = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
  EXPECT_LT(angleDeg(m.axis.crown, a.crownDirection()), giveAxis ? 1e-9 : 0.25) << m.axis.source;
  // The cusp plane reported beside it (not when the axis is given).
  EXPECT_EQ(m.alternative.has_value(), !giveAxis);
  if (m.alternative) {
    const double off = std::min(angleDeg(m.alternative->crown, truthCuspNormal(a)), angleDeg(m.alternative->crown, -truthCuspNormal(a)));
    EXPECT_LT(off, 0.1) << m.alternative->source;
    EXPECT_NEAR(m.alternativeLeanDeg, angleDeg(m.alternative->crown, m.axis.crown), 1e-9);
    std::printf("%s tilt (%g, %g): cusp plane %.4f deg off the truth tips' plane, %.2f deg from the gum line\n",
                phantom::jawName(jaw), tiltX, tiltY, off, m.alternativeLeanDeg);
  }
  const Errors e = checkTeeth(m, a);
  checkArchValues(m, a);
  std::printf("%s%s tilt (%g, %g)%s: axis %.4f deg off (%s, %d passes); max error MD %.3f, VL %.3f, crown height %.3f, contact %.3f, "
              "centre %.3f mm; %.3f s\n",
              kind == testing::OracleMesh::Analytic ? "" : "reconstructed ", phantom::jawName(jaw), tiltX, tiltY, giveAxis ? " axis given" : "", angleDeg(m.axis.crown, a.crownDirection()),
              m.axis.source.c_str(), m.axis.iterations, e.md, e.vl, e.height, e.contact, e.centre, seconds);
}

TEST(Measurements, MaxillaryUprightMatchesGroundTruth) { checkArch(Jaw::Maxillary, 0, 0, false); }
TEST(Measurements, MandibleUprightMatchesGroundTruth) { checkArch(Jaw::Mandible, 0, 0, false); }
TEST(Measurements, MaxillaryTiltedFittedAxisMatchesGroundTruth) { checkArch(Jaw::Maxillary, 3, -2, false); }
TEST(Measurements, MandibleTiltedGivenAxisMatchesGroundTruth) { checkArch(Jaw::Mandible, -2, 4, true); }

// The same through the project's reconstruction (voxelised crowns, surfaceFromVolume at
// 0.2 mm): its slice and contour error added, still within the tolerance.
TEST(Measurements, ReconstructedTiltedMaxillaryWithinTolerance) {
  checkArch(Jaw::Maxillary, 3, -2, false, testing::OracleMesh::Reconstructed);
}
TEST(Measurements, ReconstructedTiltedMandibleWithinTolerance) {
  checkArch(Jaw::Mandible, -2, 4, false, testing::OracleMesh::Reconstructed);
}

TEST(Measurements, BoltonRatiosWithinOnePercent) {
  const phantom::ExamLayout layout = testing::phantomLayout(ExamMode::Pair, Jaw::Maxillary, 1, 2);
  const OracleArch up = testing::oracleArch(layout, Jaw::Maxillary), low = testing::oracleArch(layout, Jaw::Mandible);
  const ExamMeasurements e = measureExam(measureInPhantomFrame(up.teeth, batch::Arch::Maxillary),
                                         measureInPhantomFrame(low.teeth, batch::Arch::Mandible));
  auto sum = [](const OracleArch& a, int last) {
    double s = 0;
    for (const phantom::ToothModel& t : a.truth)
      if (t.spec.fdi % 10 <= last) s += t.spec.mesiodistal;
    return s;
  };
  const double overall = 100 * sum(low, 6) / sum(up, 6), anterior = 100 * sum(low, 3) / sum(up, 3);
  const Measurement* bo = e.find("bolton-overall");
  const Measurement* ba = e.find("bolton-anterior");
  ASSERT_TRUE(bo && ba && bo->value && ba->value);
  EXPECT_EQ(bo->unit, "%");
  EXPECT_NEAR(*bo->value / overall, 1.0, 0.01);
  EXPECT_NEAR(*ba->value / anterior, 1.0, 0.01);
  EXPECT_EQ(bo->landmarks.size(), 48u);  // both contacts of 24 teeth
  EXPECT_EQ(ba->landmarks.size(), 24u);
  std::printf("Bolton overall %.3f %% (truth %.3f), anterior %.3f %% (truth %.3f)\n", *bo->value, overall, *ba->value,
              anterior);
}

TEST(Measurements, OneArchHasBoltonAbsentNotZero) {
  const phantom::ExamLayout layout = testing::phantomLayout(ExamMode::SingleJaw, Jaw::Mandible);
  const OracleArch low = testing::oracleArch(layout, Jaw::Mandible, 0.3);
  const ExamMeasurements e = measureExam(std::nullopt, measureArch(low.teeth, batch::Arch::Mandible));
  for (const char* name : {"bolton-overall", "bolton-anterior"}) {
    const Measurement* b = e.find(name);
    ASSERT_TRUE(b);
    EXPECT_FALSE(b->value.has_value());
    EXPECT_NE(b->absentReason.find("maxillary was not measured"), std::string::npos) << b->absentReason;
  }
}

TEST(Measurements, MissingCanineAndMolarGiveAbsentValuesWithReasons) {
  const phantom::ExamLayout layout = testing::phantomLayout(ExamMode::Pair, Jaw::Maxillary);
  const OracleArch up = testing::oracleArch(layout, Jaw::Maxillary, 0.3), low = testing::oracleArch(layout, Jaw::Mandible, 0.3);
  const auto upper = testing::withoutTeeth(up.teeth, {23, 26});
  const ArchMeasurements m = measureInPhantomFrame(upper, batch::Arch::Maxillary);
  EXPECT_EQ(m.teeth.size(), 12u);
  EXPECT_EQ(m.find("mesiodistal-width", 23), nullptr);
  for (const auto& [name, reason] : {std::pair{"inter-canine-width", "tooth 23 missing"},
                                     std::pair{"inter-molar-width", "tooth 26 missing"},
                                     std::pair{"arch-length", "tooth 26 missing"}}) {
    const Measurement* v = m.find(name);
    ASSERT_TRUE(v) << name;
    EXPECT_FALSE(v->value.has_value()) << name;
    EXPECT_EQ(v->absentReason, reason);
    EXPECT_TRUE(v->landmarks.empty());
  }
  // The teeth that are there are still measured right: the arch fit survives the gaps.
  for (int fdi : {22, 24, 25, 27}) {
    const Measurement* md = m.find("mesiodistal-width", fdi);
    ASSERT_TRUE(md && md->value);
    EXPECT_NEAR(*md->value, up.tooth(fdi).spec.mesiodistal, kTolerance) << fdi;
  }
  const ExamMeasurements e = measureExam(m, measureArch(low.teeth, batch::Arch::Mandible));
  for (const char* name : {"bolton-overall", "bolton-anterior"}) {
    const Measurement* b = e.find(name);
    ASSERT_TRUE(b && !b->value);
    EXPECT_EQ(b->absentReason, std::string("teeth missing: 23") + (std::string(name) == "bolton-overall" ? ", 26" : ""));
  }
  // The files: absent values carry the reason (CSV-quoted where it holds a comma), no value.
  const std::string csv = measurementsCsv(e), xml = measurementsXml(e);
  EXPECT_NE(csv.find("\r\nboth,,bolton-overall,,%,\"teeth missing: 23, 26\",\r\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\r\nmaxillary,,inter-canine-width,,mm,tooth 23 missing,\r\n"), std::string::npos);
  EXPECT_NE(xml.find("<measurement name=\"inter-molar-width\" unit=\"mm\" absent=\"tooth 26 missing\" />"),
            std::string::npos) << xml.substr(0, 2000);
  EXPECT_NE(xml.find("<measurement name=\"bolton-overall\" unit=\"%\" absent=\"teeth missing: 23, 26\" />"),
            std::string::npos);
  EXPECT_EQ(xml.find("tooth=\"23\""), std::string::npos);
}

TEST(Measurements, MissingPremolarIsBridgedInTheArchLength) {
  const phantom::ExamLayout layout = testing::phantomLayout(ExamMode::SingleJaw, Jaw::Maxillary);
  const OracleArch up = testing::oracleArch(layout, Jaw::Maxillary, 0.3);
  const ArchMeasurements full = measureInPhantomFrame(up.teeth, batch::Arch::Maxillary);
  const ArchMeasurements gap = measureInPhantomFrame(testing::withoutTeeth(up.teeth, {14}), batch::Arch::Maxillary);
  const Measurement* a = full.find("arch-length");
  const Measurement* b = gap.find("arch-length");
  ASSERT_TRUE(a && b && a->value && b->value);
  EXPECT_NEAR(*a->value, trueArchLength(up), kTolerance);
  EXPECT_NEAR(*b->value, trueArchLength(up, {14}), kTolerance);
  ASSERT_EQ(b->landmarks.size(), 11u);
  EXPECT_EQ(b->landmarks[1].name, "mesial-contact");
  EXPECT_EQ(b->landmarks[1].fdi, 15);
  EXPECT_EQ(b->landmarks[2].name, "distal-contact");
  EXPECT_EQ(b->landmarks[2].fdi, 13);
}

// The default frame is the occlusal plane through the cusps: on the tilted phantom, with
// teeth missing on both sides, it is the plane through the remaining truth tips, and the
// gum line is reported beside it; two incisors' tips span no plane: the gum line is used.
TEST(Measurements, CuspPlaneFrameHoldsWithMissingTeeth) {
  const phantom::ExamLayout layout = testing::phantomLayout(ExamMode::SingleJaw, Jaw::Mandible, -2, 3);
  const OracleArch low = testing::oracleArch(layout, Jaw::Mandible, 0.3);
  for (const std::vector<int>& missing : std::vector<std::vector<int>>{{}, {36, 44}, {47, 37, 31, 42, 35}}) {
    const ArchMeasurements m = measureArch(testing::withoutTeeth(low.teeth, missing), batch::Arch::Mandible);
    SCOPED_TRACE(std::to_string(missing.size()) + " missing");
    EXPECT_EQ(m.axis.source, "fitted to the cusp tips");
    EXPECT_GT(dot(m.axis.crown, low.crownDirection()), 0);  // towards the tips
    EXPECT_LT(std::min(angleDeg(m.axis.crown, truthCuspNormal(low, missing)), angleDeg(m.axis.crown, -truthCuspNormal(low, missing))), 0.1);
    ASSERT_TRUE(m.alternative);
    EXPECT_EQ(m.alternative->source, "fitted to the cervical cuts");
    EXPECT_LT(angleDeg(m.alternative->crown, low.crownDirection()), 0.25);
    EXPECT_GT(m.alternativeLeanDeg, 2);  // the phantom's tips fall from the incisors to the molars
    // Crown heights are taken along the cusp plane's normal.
    const ToothLandmarks* t = m.tooth(33);
    ASSERT_TRUE(t);
    EXPECT_NEAR(m.find("crown-height", 33)->value.value(), dot(t->highestPoint - t->cervicalPoint, m.axis.crown), 1e-9);
  }
  std::vector<ToothMesh> sextant;
  for (const ToothMesh& t : low.teeth)
    if (t.fdi >= 31 && t.fdi <= 32) sextant.push_back(t);
  const ArchMeasurements m = measureArch(sextant, batch::Arch::Mandible);
  EXPECT_EQ(m.axis.source.find("(the cusp tips span no plane)") == std::string::npos, false) << m.axis.source;
  EXPECT_FALSE(m.alternative);
}

TEST(Measurements, BadTeethAreRefusedByNumber) {
  const phantom::ExamLayout layout = testing::phantomLayout(ExamMode::SingleJaw, Jaw::Maxillary);
  const OracleArch up = testing::oracleArch(layout, Jaw::Maxillary, 0.4);
  auto expectBad = [](const std::vector<ToothMesh>& teeth, batch::Arch arch, const std::string& what) {
    try {
      measureArch(teeth, arch, {std::nullopt, "teeth"});
      ADD_FAILURE() << "accepted: " << what;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expectBad({}, batch::Arch::Maxillary, "no teeth");
  expectBad(up.teeth, batch::Arch::Mandible, "tooth 11 is a maxillary tooth, but the arch is the mandible");
  auto twice = up.teeth;
  twice.push_back(up.teeth[3]);
  expectBad(twice, batch::Arch::Maxillary, "tooth 14 given twice");
  auto badNumber = up.teeth;
  badNumber[0].fdi = 19;
  expectBad(badNumber, batch::Arch::Maxillary, "FDI number 19 is not a permanent tooth");
  auto nan = up.teeth;
  nan[2].mesh.vertices[5].x = std::nan("");
  expectBad(nan, batch::Arch::Maxillary, "tooth 13: non-finite vertex coordinate");
  auto index = up.teeth;
  index[1].mesh.triangles[0][1] = 1u << 30;
  expectBad(index, batch::Arch::Maxillary, "tooth 12: triangle index out of range");
  auto huge = up.teeth;
  for (Vec3& v : huge[4].mesh.vertices) v = v * 5.0;
  expectBad(huge, batch::Arch::Maxillary, "not one tooth crown");
  auto empty = up.teeth;
  empty[5].mesh = {};
  expectBad(empty, batch::Arch::Maxillary, "tooth 16: mesh has fewer than 4 triangles");
}

}  // namespace
}  // namespace divitor::ortho
