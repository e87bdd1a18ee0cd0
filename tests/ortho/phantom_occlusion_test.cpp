// Occlusion correction on phantom pairs, judged by the pair's true transform
// (ground-truth.json "occlusion"), and the marks' failure modes on real volumes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/dicom/series.h"
#include "core/error/error.h"
#include "core/mesh/mesh_file.h"
#include "core/ortho/occlusion.h"
#include "core/ortho/reference_marks.h"
#include "core/phantom/phantom_writer.h"
#include "tests/testing/testing.h"

namespace divitor::ortho {
namespace {

using nlohmann::json;

struct PairCase {
  const char* name;
  double tiltX, tiltY, shiftX, shiftY, gap;
};

struct Pair {
  Volume maxillary, mandible;
  json truth;
  std::filesystem::path dir;
};

// Phantom pairs are seconds each: made once per process, kept for every test.
const Pair& phantomPair(const PairCase& c) {
  static testing::TempDir root("divitor-ortho");
  static std::map<std::string, std::unique_ptr<Pair>> cache;
  auto& slot = cache[c.name];
  if (slot) return *slot;
  phantom::PhantomRequest request;
  request.exam.mode = phantom::ExamMode::Pair;
  request.exam.tiltX = c.tiltX, request.exam.tiltY = c.tiltY;
  request.exam.shiftX = c.shiftX, request.exam.shiftY = c.shiftY;
  request.exam.gap = c.gap;
  request.surfaceSpacing = 2;  // the true surface is not used here
  request.out = root.path() / c.name;
  phantom::writePhantom(request);
  auto pair = std::make_unique<Pair>();
  auto load = [](const std::filesystem::path& dir) {
    return dicom::loadVolume(dicom::assembleSeries(dicom::collectFiles({dir})));
  };
  pair->maxillary = load(request.out / "maxillary");
  pair->mandible = load(request.out / "mandible");
  std::ifstream in(request.out / "ground-truth.json");
  pair->truth = json::parse(in);
  pair->dir = request.out;
  slot = std::move(pair);
  return *slot;
}

Vec3 vec(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

Transform transform(const json& rows) {
  Transform t;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t(r, c) = rows[static_cast<size_t>(r)][static_cast<size_t>(c)].get<double>();
  return t;
}

const json& castTruth(const json& truth, const char* jaw) {
  for (const json& c : truth["casts"])
    if (c["jaw"] == jaw) return c;
  throw std::runtime_error("no cast in the ground truth");
}

double residualAngleDeg(const Transform& a, const Transform& b) {
  return rotationAngleDeg(a.linear() * b.linear().transposed());
}

class PhantomOcclusion : public ::testing::TestWithParam<PairCase> {};

TEST_P(PhantomOcclusion, MatchesTheTrueTransform) {
  const PairCase& c = GetParam();
  const Pair& p = phantomPair(c);
  const std::vector<NeedleMark> up = detectReferenceMarks(p.maxillary, batch::Arch::Maxillary, "maxillary");
  const std::vector<NeedleMark> low = detectReferenceMarks(p.mandible, batch::Arch::Mandible, "mandible");
  ASSERT_EQ(up.size(), 1u);
  ASSERT_EQ(low.size(), 1u);
  const Vec3 trueUp = vec(castTruth(p.truth, "maxillary")["referenceMark"]["tip"]);
  const Vec3 trueLow = vec(castTruth(p.truth, "mandible")["referenceMark"]["tip"]);
  const double tipErrUp = norm(up[0].tip - trueUp), tipErrLow = norm(low[0].tip - trueLow);
  EXPECT_LT(tipErrUp, 0.1);
  EXPECT_LT(tipErrLow, 0.1);

  const OcclusionCorrection o = computeOcclusion(up[0], low[0], c.name);
  const json& occ = p.truth["occlusion"];
  const Transform trueMand = transform(occ["mandibleToCorrectedOcclusion"]);
  const Transform trueMax = transform(occ["maxillaryBedSlopeCorrection"]);
  const double angleMand = residualAngleDeg(o.mandible, trueMand), angleMax = residualAngleDeg(o.maxillary, trueMax);
  const double shiftMand = norm(o.mandible.translationPart() - trueMand.translationPart());
  const double shiftMax = norm(o.maxillary.translationPart() - trueMax.translationPart());
  std::printf("[%s] tip error %.3f / %.3f mm, dist_Z %.3f, |V| %.3f (gap %.1f), slope %.3f deg, "
              "residual angle %.4f deg, residual translation %.4f mm, tilt x %.3f y %.3f\n",
              c.name, tipErrUp, tipErrLow, o.distZ, norm(o.errorVector), c.gap, o.slopeDeg, angleMand, shiftMand,
              o.tiltXDeg, o.tiltYDeg);
  EXPECT_LE(angleMand, 0.1);
  EXPECT_LE(angleMax, 0.1);
  EXPECT_LE(shiftMand, 0.25);
  EXPECT_LE(shiftMax, 0.25);
  EXPECT_NEAR(o.mandible.determinant(), 1, 1e-9);
  EXPECT_NEAR(o.maxillary.determinant(), 1, 1e-9);
  EXPECT_NEAR(o.tiltXDeg, c.tiltX, 0.1);
  EXPECT_NEAR(o.tiltYDeg, c.tiltY, 0.1);
  // Not the upside-down reading: the correction is the small bed slope.
  EXPECT_NEAR(o.slopeDeg, rotationAngleDeg(trueMax.linear()), 0.1);
  // A point of the mandible (its needle's buried end) lands where the truth puts it.
  const Vec3 far = vec(castTruth(p.truth, "mandible")["referenceMark"]["end"]);
  EXPECT_LT(norm(o.mandible.applyToPoint(far) - trueMand.applyToPoint(far)), 0.25);
}

INSTANTIATE_TEST_SUITE_P(Pairs, PhantomOcclusion,
                         ::testing::Values(PairCase{"level", 0, 0, 0, 0, 15}, PairCase{"x1_shifted", 1, 0, 4, -3, 12},
                                           PairCase{"y1", 0, 1, 0, 0, 15}, PairCase{"xy1_shifted", 1, -1, -5, 3, 15},
                                           PairCase{"y3_gap20", 0, 3, 0, 0, 20},
                                           PairCase{"xy3_shifted", 3, 3, -8, 6, 15},
                                           PairCase{"x3_ym1", 3, -1, 0, 10, 10}),
                         [](const auto& pairInfo) { return std::string(pairInfo.param.name); });

const PairCase kBad{"xy3_shifted", 3, 3, -8, 6, 15};

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PhantomMarks, MissingNeedleIsAClearError) {
  Volume v = phantomPair(kBad).mandible;
  for (int16_t& h : v.hu)
    if (h > 2500) h = 1800;  // the needle becomes plaster
  const std::string e = errorOf([&] { detectReferenceMarks(v, batch::Arch::Mandible, "mandible/"); });
  EXPECT_NE(e.find("mandible/: reference mark missing"), std::string::npos) << e;
}

TEST(PhantomMarks, ASecondNeedleBesideTheCastIsAClearError) {
  // A second long thin rod beside the needle: which is the mark cannot be told.
  const Pair& p = phantomPair(kBad);
  Volume v = p.maxillary;
  const NeedleMark real = detectReferenceMarks(v, batch::Arch::Maxillary, "maxillary/")[0];
  const int ci = static_cast<int>(real.column) + 12, cj = static_cast<int>(real.row);
  for (int k = 10; k < 40; ++k)
    for (int j = cj; j < cj + 3; ++j)
      for (int i = ci; i < ci + 3; ++i) v.hu[v.index(i, j, k)] = 3000;
  const std::string e = errorOf([&] { detectReferenceMarks(v, batch::Arch::Maxillary, "maxillary/"); });
  EXPECT_NE(e.find("maxillary/: found 2 needle-like metal components, expected 1"), std::string::npos) << e;
}

TEST(PhantomMarks, TheBoxsOtherMetalIsNamedButNotTakenForAMark) {
  // A screw (as wide as it is long) and a rod far from the cast: the needle is still the mark.
  const Pair& p = phantomPair(kBad);
  Volume v = p.maxillary;
  const NeedleMark real = detectReferenceMarks(v, batch::Arch::Maxillary, "maxillary/")[0];
  for (int k = 20; k < 28; ++k)
    for (int j = 20; j < 28; ++j)
      for (int i = 60; i < 68; ++i) v.hu[v.index(i, j, k)] = 3000;
  for (int k = 10; k < 40; ++k)
    for (int j = 2; j < 5; ++j)
      for (int i = 2; i < 5; ++i) v.hu[v.index(i, j, k)] = 3000;
  const NeedleMark got = detectReferenceMarks(v, batch::Arch::Maxillary, "maxillary/")[0];
  EXPECT_LT(norm(got.tip - real.tip), 1e-9);
  // With the needle gone, the error lists what was seen and why it is no mark.
  Volume bare = p.maxillary;
  for (int16_t& h : bare.hu)
    if (h > 2500) h = 1800;
  for (int k = 20; k < 28; ++k)
    for (int j = 20; j < 28; ++j)
      for (int i = 60; i < 68; ++i) bare.hu[bare.index(i, j, k)] = 3000;
  const std::string e = errorOf([&] { detectReferenceMarks(bare, batch::Arch::Maxillary, "maxillary/"); });
  EXPECT_NE(e.find("maxillary/: reference mark missing: found 0 needle-like metal components"), std::string::npos) << e;
  EXPECT_NE(e.find(": not a needle ("), std::string::npos) << e;
}

TEST(PhantomMarks, ARodFarFromTheCastIsNoMark) {
  Volume v = phantomPair(kBad).maxillary;
  for (int16_t& h : v.hu)
    if (h > 2500) h = 1800;
  for (int k = 10; k < 40; ++k)
    for (int j = 2; j < 5; ++j)
      for (int i = 2; i < 5; ++i) v.hu[v.index(i, j, k)] = 3000;
  const std::string e = errorOf([&] { detectReferenceMarks(v, batch::Arch::Maxillary, "maxillary/"); });
  EXPECT_NE(e.find("reference mark missing"), std::string::npos) << e;
  EXPECT_NE(e.find("mm from the cast"), std::string::npos) << e;
}

TEST(PhantomMarks, TheTipIsTheEndTowardsTheCrownsForEveryMountAndOrientation) {
  // Needles held by the box in air (both ends in air), leaning, the box either way round,
  // a box screw beside each cast: each tip within 0.1 mm of the truth, the occlusion
  // within 0.1 degrees and 0.25 mm.
  for (const bool turned : {false, true})
    for (const auto mount : {phantom::NeedleMount::InAir, phantom::NeedleMount::InBase}) {
      SCOPED_TRACE(std::string(turned ? "maxillary below, " : "maxillary above, ") + phantom::needleMountName(mount));
      testing::TempDir dir("marks-mount");
      phantom::PhantomRequest request;
      request.exam.mode = phantom::ExamMode::Pair;
      request.exam.tiltX = 2, request.exam.tiltY = -1;
      request.exam.variation.maxillaryBelow = turned;
      request.exam.variation.needleMount = mount;
      request.exam.variation.needleLeanDeg[0] = 7, request.exam.variation.needleLeanAzimuth[0] = 30;
      request.exam.variation.needleLeanDeg[1] = 4, request.exam.variation.needleLeanAzimuth[1] = 200;
      request.exam.variation.extraMetal = true;
      request.exam.variation.ridgeHeight = 5;
      request.surfaceSpacing = 2;
      request.out = dir.path();
      phantom::writePhantom(request);
      auto load = [&](const char* f) { return dicom::loadVolume(dicom::assembleSeries(dicom::collectFiles({dir.path() / f}))); };
      std::ifstream in(dir.path() / "ground-truth.json");
      const json truth = json::parse(in);
      const NeedleMark up = detectReferenceMarks(load("maxillary"), batch::Arch::Maxillary, "maxillary")[0];
      const NeedleMark low = detectReferenceMarks(load("mandible"), batch::Arch::Mandible, "mandible")[0];
      EXPECT_LT(norm(up.tip - vec(castTruth(truth, "maxillary")["referenceMark"]["tip"])), 0.1);
      EXPECT_LT(norm(low.tip - vec(castTruth(truth, "mandible")["referenceMark"]["tip"])), 0.1);
      const OcclusionCorrection o = computeOcclusion(up, low, "exam");
      EXPECT_EQ(o.boxTurned, turned);
      // The mandible's pose relative to the maxillary: the residual of the method's
      // translation against the true mark vector (both casts ride the same box).
      const Vec3 trueVector = vec(truth["occlusion"]["markVectorMaxillaryMinusMandible"]);
      EXPECT_LT(norm(o.errorVector - trueVector), 0.25);
      EXPECT_LT(std::acos(std::min(1.0, dot(normalized(o.errorVector), normalized(trueVector)))) * 180 / M_PI, 0.1);
    }
}

TEST(PhantomMarks, ManualOverrideReplacesDetection) {
  const Pair& p = phantomPair(kBad);
  const NeedleMark up = detectReferenceMarks(p.maxillary, batch::Arch::Maxillary, "maxillary")[0];
  batch::ReferenceMarks marks;
  marks.manual.push_back({batch::Arch::Maxillary, up.tipSlice(), up.column + 0.25, up.row});
  const std::vector<NeedleMark> got = seriesReferenceMarks(p.maxillary, batch::Arch::Maxillary, marks, "maxillary");
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(got[0].manual);
  EXPECT_EQ(got[0].sliceIndex, up.tipSlice());
  EXPECT_EQ(got[0].column, up.column + 0.25);
  // Detection off and no manual mark for the mandible: missing, not guessed.
  marks.detect = false;
  const std::string e = errorOf([&] { seriesReferenceMarks(p.mandible, batch::Arch::Mandible, marks, "mandible"); });
  EXPECT_NE(e.find("mandible: reference mark missing"), std::string::npos) << e;
}

TEST(PhantomMarks, ManualMarksSwappedAreAClearError) {
  const Pair& p = phantomPair(kBad);
  const NeedleMark up = detectReferenceMarks(p.maxillary, batch::Arch::Maxillary, "maxillary")[0];
  const NeedleMark low = detectReferenceMarks(p.mandible, batch::Arch::Mandible, "mandible")[0];
  // The maxillary series given the mandible's tip and the other way round.
  batch::ReferenceMarks marks;
  marks.detect = false;
  marks.manual.push_back({batch::Arch::Maxillary, low.tipSlice(), low.column, low.row});
  marks.manual.push_back({batch::Arch::Mandible, up.tipSlice(), up.column, up.row});
  const std::string e = errorOf([&] {
    const NeedleMark a = seriesReferenceMarks(p.maxillary, batch::Arch::Maxillary, marks, "maxillary")[0];
    const NeedleMark b = seriesReferenceMarks(p.mandible, batch::Arch::Mandible, marks, "mandible")[0];
    computeOcclusion(a, b, "exam");
  });
  EXPECT_FALSE(e.empty());
  EXPECT_NE(e.find("mark"), std::string::npos) << e;
}

TEST(PhantomMarks, ManualMarkOutsideOrOffMetalIsAClearError) {
  const Pair& p = phantomPair(kBad);
  batch::ReferenceMark m{batch::Arch::Maxillary, p.maxillary.size[2] + 3, 10, 10};
  EXPECT_NE(errorOf([&] { manualReferenceMark(p.maxillary, m, "maxillary"); }).find("outside the volume"),
            std::string::npos);
  m.slice = 5;
  EXPECT_NE(errorOf([&] { manualReferenceMark(p.maxillary, m, "maxillary"); }).find("no metal"), std::string::npos);
}

TEST(PhantomMarks, BothJawsInOneSeries) {
  testing::TempDir dir("divitor-ortho-both");
  phantom::PhantomRequest request;
  request.exam.mode = phantom::ExamMode::SingleSeries;
  request.exam.tiltX = 1, request.exam.tiltY = -2, request.exam.gap = 14;
  request.surfaceSpacing = 2;
  request.out = dir.path();
  phantom::writePhantom(request);
  const Volume v = dicom::loadVolume(dicom::assembleSeries(dicom::collectFiles({dir.path() / "both"})));
  std::ifstream in(dir.path() / "ground-truth.json");
  const json truth = json::parse(in);
  const std::vector<NeedleMark> marks = detectReferenceMarks(v, batch::Arch::Both, "both");
  ASSERT_EQ(marks.size(), 2u);
  EXPECT_EQ(marks[0].role, batch::Arch::Maxillary);
  EXPECT_EQ(marks[1].role, batch::Arch::Mandible);
  EXPECT_LT(norm(marks[0].tip - vec(castTruth(truth, "maxillary")["referenceMark"]["tip"])), 0.1);
  EXPECT_LT(norm(marks[1].tip - vec(castTruth(truth, "mandible")["referenceMark"]["tip"])), 0.1);
  const OcclusionCorrection o = computeOcclusion(marks[0], marks[1], "both");
  const Transform trueMand = transform(truth["occlusion"]["mandibleToCorrectedOcclusion"]);
  EXPECT_LE(residualAngleDeg(o.mandible, trueMand), 0.1);
  EXPECT_LE(norm(o.mandible.translationPart() - trueMand.translationPart()), 0.25);
  // A single-arch reading of it sees one needle too many.
  EXPECT_NE(errorOf([&] { detectReferenceMarks(v, batch::Arch::Maxillary, "both"); }).find("found 2 needle-like metal components"),
            std::string::npos);
}

TEST(OccludeCommand, PrintsTheCorrectionAndWritesTheModel) {
  const Pair& p = phantomPair(kBad);
  const std::string out = (p.dir / "occluded.stl").string();
  const auto r = testing::run({testing::binaryPath("divitor").string(), "occlude", "--maxillary",
                               (p.dir / "maxillary").string(), "--mandible", (p.dir / "mandible").string(), "-o", out});
  ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("det R: 1.000000000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bed slope: 4.2"), std::string::npos) << r.out;  // Ry(3)·Rx(3): 4.24 degrees
  EXPECT_NE(r.out.find("maxillary mark: slice"), std::string::npos) << r.out;
  // By content: the two needle tip faces meet at the common tip point, and the model is
  // more compact than the pair as scanned (the gap closed).
  const Mesh model = readMeshFile(out);
  ASSERT_GT(model.triangles.size(), 1000u);
  const NeedleMark up = detectReferenceMarks(p.maxillary, batch::Arch::Maxillary, "maxillary")[0];
  const NeedleMark low = detectReferenceMarks(p.mandible, batch::Arch::Mandible, "mandible")[0];
  const Vec3 meet = computeOcclusion(up, low).maxillary.applyToPoint(up.tip);
  bool above = false, below = false;
  double zLo = INFINITY, zHi = -INFINITY;
  for (const Vec3& q : model.vertices) {
    zLo = std::min(zLo, q.z), zHi = std::max(zHi, q.z);
    if (std::hypot(q.x - meet.x, q.y - meet.y) < 0.8 && std::fabs(q.z - meet.z) < 0.6) {
      above = above || q.z > meet.z;
      below = below || q.z < meet.z;
    }
  }
  EXPECT_TRUE(above && below);
  const double scanned = p.maxillary.toPatient(0, 0, p.maxillary.size[2] - 1).z - p.mandible.origin.z;
  EXPECT_LT(zHi - zLo, scanned - 0.8 * kBad.gap);
  // A series with no mark: a clear error, exit 1.
  const auto bad = testing::run({testing::binaryPath("divitor").string(), "occlude", "--maxillary",
                                 (p.dir / "maxillary").string(), "--mandible", p.dir.string() + "/no-such-series"});
  EXPECT_EQ(bad.exitCode, 1);
}

}  // namespace
}  // namespace divitor::ortho
