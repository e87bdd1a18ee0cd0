// The real-crowns phantom (../shared/data/real-crowns-case0): the cast is closed plaster
// under every crown, its occlusal plane goes through the cusp tips, the ground truth's
// widths agree with a computation of the test's own on the crown files, and the written
// series reads back with every crown's plaster where the ground truth puts it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <cstdlib>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "tests/testing/trilinear.h"
#include "core/dicom/series.h"
#include "core/error/error.h"
#include "core/mesh/obj.h"
#include "core/mesh/validation.h"
#include "core/phantom/crown_phantom.h"
#include "core/phantom/true_surface.h"
#include "tests/testing/real_crowns.h"
#include "tests/testing/testing.h"

namespace divitor::phantom {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

Vec3 v3(const json& a) { return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()}; }

RigidTransform transformOf(const json& m) {
  RigidTransform t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.rotation(r, c) = m[static_cast<size_t>(r)][static_cast<size_t>(c)].get<double>();
    t.translation[r] = m[static_cast<size_t>(r)][3].get<double>();
  }
  return t;
}

using testing::trilinear;

TEST(CrownCast, BothArchesStandClosedOnRidgeAndBase) {
  DIVITOR_REQUIRE_REAL_CROWNS(dir);
  const auto files = findCrownFiles(dir);
  ASSERT_EQ(files.size(), 28u);
  for (Jaw jaw : {Jaw::Maxillary, Jaw::Mandible}) {
    const CrownCast cast = buildCrownCast(files, jaw, {});
    ASSERT_EQ(cast.teeth.size(), 14u);
    EXPECT_EQ(cast.teeth.front().fdi, jaw == Jaw::Maxillary ? 17 : 47);
    EXPECT_EQ(cast.teeth.back().fdi, jaw == Jaw::Maxillary ? 27 : 37);
    for (const Mesh* m : {&cast.base, &cast.ridge}) {
      ValidationOptions vo;
      vo.checkSelfIntersections = true;
      const MeshReport r = validateMesh(*m, vo);
      EXPECT_TRUE(r.closed() && r.consistentlyOriented()) << jawName(jaw);
      EXPECT_EQ(r.selfIntersectingPairs, 0u) << jawName(jaw);
      EXPECT_GT(signedVolume(*m), 0);
    }
    // The base's face lies ridgeHeight below the mean gum level, its back baseThickness further.
    double meanGum = 0;
    for (const CrownTruth& t : cast.teeth) meanGum += t.gumLevel * cast.up;
    meanGum /= 14;
    EXPECT_LE(cast.baseFaceZ * cast.up, meanGum - 5 + 1e-9);
    EXPECT_GT(cast.baseFaceZ * cast.up, meanGum - 5 - 3);
    EXPECT_NEAR(std::fabs(cast.baseFaceZ - cast.baseBackZ), 12, 1e-9);
    // The occlusal plane z = 0 through the cusp tips (a few tenths of a mm off it each).
    EXPECT_LT(cast.plane.rmsResidual, 1.0);
    EXPECT_LT(cast.plane.iterations, 50);
    double meanTip = 0;
    for (const CrownTruth& t : cast.teeth) meanTip += t.cuspTip.z;
    EXPECT_NEAR(meanTip / 14, 0, 1e-6);
    for (const CrownTruth& t : cast.teeth) {
      // Each crown sinks `sink` into the ridge; its tips are on the crown side of the gum.
      double lowest = INFINITY;
      for (const Vec3& v : t.mesh.vertices) lowest = std::min(lowest, v.z * cast.up);
      EXPECT_NEAR(t.gumLevel * cast.up - lowest, 1.0, 1e-9) << t.fdi;
      EXPECT_GT(t.crownHeight, 3.0) << t.fdi;
      EXPECT_LT(t.crownHeight, 11.0) << t.fdi;
      EXPECT_GT(t.mesiodistal, 4.0) << t.fdi;
      EXPECT_LT(t.mesiodistal, 13.0) << t.fdi;
    }
  }
  // The README's rough figures for this patient.
  const CrownCast upper = buildCrownCast(files, Jaw::Maxillary, {});
  const CrownCast lower = buildCrownCast(files, Jaw::Mandible, {});
  EXPECT_NEAR(upper.tooth(11)->mesiodistal, 8.5, 0.3);
  EXPECT_NEAR(upper.tooth(21)->mesiodistal, 8.5, 0.3);
  EXPECT_NEAR(lower.tooth(41)->mesiodistal, 5.1, 0.3);
  EXPECT_NEAR(upper.tooth(16)->mesiodistal, 12, 0.5);
}

// The ground truth (JSON) against the test's own computation on the crown files: their
// vertices mapped by the JSON's matrices, cut at the gum level by the test, measured
// along the JSON's directions; the cusp tips' plane refitted here.
TEST(CrownPhantom, GroundTruthWidthsMatchAnIndependentComputation) {
  DIVITOR_REQUIRE_REAL_CROWNS(dir);
  CrownPhantomRequest r;
  r.crowns = dir;
  r.pair = true;
  r.tiltX = 2;
  r.tiltY = -1.5;
  r.shiftX = 3;
  const CrownExam exam = layoutCrownExam(r);
  const json gt = json::parse(crownGroundTruthJson(exam, {}, {}));
  ASSERT_EQ(gt["casts"].size(), 2u);
  for (const json& cast : gt["casts"]) {
    const RigidTransform toPatient = transformOf(cast["occlusalToPatient"]);
    const RigidTransform toO = transformOf(cast["meshToOcclusal"]);
    const double up = cast["arch"]["crownDirectionOcclusal"];
    ASSERT_EQ(cast["teeth"].size(), 14u);
    std::vector<Vec3> tipsO;
    for (const json& t : cast["teeth"]) {
      const Mesh m = readObj(dir / t["file"].get<std::string>());
      const double gum = t["gumLevelOcclusal"];
      // The crown above the gum: vertices on the crown side, and every edge's crossing of it.
      std::vector<Vec3> kept;
      for (const Triangle& tri : m.triangles)
        for (int e = 0; e < 3; ++e) {
          const Vec3 a = toO.apply(m.vertices[tri[static_cast<size_t>(e)]]);
          const Vec3 b = toO.apply(m.vertices[tri[static_cast<size_t>((e + 1) % 3)]]);
          const double ha = up * (a.z - gum), hb = up * (b.z - gum);
          if (ha >= 0) kept.push_back(a);
          if ((ha < 0) != (hb < 0)) kept.push_back(a + (b - a) * (ha / (ha - hb)));
        }
      const Vec3 distal = v3(t["distalDirection"]), buccal = v3(t["buccalDirection"]), crown = v3(t["crownDirection"]);
      EXPECT_NEAR(dot(distal, crown), 0, 1e-9);
      EXPECT_NEAR(dot(buccal, distal), 0, 1e-9);
      double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
      for (const Vec3& p : kept) {
        const Vec3 q = toPatient.apply(p);
        const double h[3] = {dot(q, distal), dot(q, buccal), dot(q, crown)};
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], h[k]), hi[k] = std::max(hi[k], h[k]);
      }
      const int fdi = t["fdi"];
      EXPECT_NEAR(hi[0] - lo[0], t["mesiodistalWidth"].get<double>(), 0.05) << fdi;
      EXPECT_NEAR(hi[1] - lo[1], t["vestibulolingualWidth"].get<double>(), 0.05) << fdi;
      const double gumAlongCrown = dot(toPatient.apply({0, 0, gum}), crown);
      EXPECT_NEAR(hi[2] - gumAlongCrown, t["crownHeight"].get<double>(), 0.05) << fdi;
      // Distal points away from the midline: patient right (−x) for quadrants 1 and 4.
      const bool right = fdi / 10 == 1 || fdi / 10 == 4;
      EXPECT_GT(right ? -distal.x : distal.x, -0.2) << fdi;
      tipsO.push_back(toPatient.inverse().apply(v3(t["cuspTipOfOcclusalPlane"])));
    }
    // The tips' least-squares plane is z = 0 in O: mean z 0, no slope in x or y.
    double sx = 0, sy = 0, sz = 0, sxx = 0, syy = 0, sxy = 0, sxz = 0, syz = 0;
    for (const Vec3& p : tipsO) {
      sx += p.x, sy += p.y, sz += p.z, sxx += p.x * p.x, syy += p.y * p.y, sxy += p.x * p.y, sxz += p.x * p.z,
          syz += p.y * p.z;
    }
    const double n = static_cast<double>(tipsO.size());
    EXPECT_NEAR(sz / n, 0, 1e-6);
    const double cxx = sxx - sx * sx / n, cyy = syy - sy * sy / n, cxy = sxy - sx * sy / n;
    const double cxz = sxz - sx * sz / n, cyz = syz - sy * sz / n;
    const double det = cxx * cyy - cxy * cxy;
    const double a = (cxz * cyy - cyz * cxy) / det, b = (cyz * cxx - cxz * cxy) / det;
    EXPECT_LT(std::atan(std::hypot(a, b)) * 180 / std::numbers::pi, 0.01) << cast["jaw"];
  }
  EXPECT_NEAR(gt["occlusion"]["boltonOverallPercent"].get<double>(), 91.3, 4.0);
}

TEST(CrownPhantom, WritesAReadableSeriesWithEveryCrownsPlaster) {
  DIVITOR_REQUIRE_REAL_CROWNS(dir);
  testing::TempDir out("crown-phantom");
  CrownPhantomRequest r;
  r.crowns = dir;
  r.jaw = Jaw::Mandible;
  r.pixelSpacing = 0.4;
  r.sliceSpacing = 0.5;
  r.noiseSigma = 0;
  r.threads = 2;
  r.out = out.path();
  const CrownPhantomReport report = writeCrownPhantom(r);
  EXPECT_TRUE(report.warnings.empty()) << report.warnings.front();
  EXPECT_EQ(report.unbalancedRays, 0u);
  ASSERT_EQ(report.seriesFolders.size(), 1u);

  std::ifstream f(out / "ground-truth.json");
  const json gt = json::parse(f);
  EXPECT_EQ(gt["model"], "real-crowns");
  const json& s = gt["series"][0];
  const dicom::AssembledSeries series = dicom::assembleSeries(dicom::collectFiles({out / "mandible"}));
  ASSERT_TRUE(series.ok()) << series.errorSummary();
  EXPECT_EQ(series.header.series.description, "Mandible");
  EXPECT_EQ(series.header.series.instanceUid, s["seriesInstanceUid"].get<std::string>());
  const Volume v = dicom::loadVolume(series);
  EXPECT_EQ(v.size[2], s["size"][2].get<int>());
  EXPECT_NEAR(v.spacing.x, 0.4, 1e-6);
  EXPECT_NEAR(v.spacing.z, 0.5, 1e-6);
  const double threshold = gt["hu"]["threshold"];

  // Every crown: plaster fills much of its box between 1 mm above the gum and 0.5 mm below its tip.
  const json& cast = gt["casts"][0];
  const RigidTransform toPatient = transformOf(cast["occlusalToPatient"]);
  for (const json& t : cast["teeth"]) {
    const Vec3 lo = v3(t["visibleBox"]["lo"]), hi = v3(t["visibleBox"]["hi"]);
    const double gumZ = toPatient.apply({0, 0, t["gumLevelOcclusal"].get<double>()}).z;
    const double tipZ = v3(t["tip"]).z;
    size_t inside = 0, total = 0;
    for (int k = 0; k < v.size[2]; ++k) {
      const double z = v.origin.z + k * v.spacing.z;
      if (z < std::min(gumZ, tipZ) + 1.0 || z > std::max(gumZ, tipZ) - 0.5) continue;
      for (int j = 0; j < v.size[1]; ++j)
        for (int i = 0; i < v.size[0]; ++i) {
          const double x = v.origin.x + i * v.spacing.x, y = v.origin.y + j * v.spacing.y;
          if (x < lo.x || x > hi.x || y < lo.y || y > hi.y) continue;
          ++total;
          inside += v.at(i, j, k) >= threshold;
        }
    }
    ASSERT_GT(total, 0u) << t["fdi"];
    EXPECT_GT(static_cast<double>(inside) / static_cast<double>(total), 0.3) << "tooth " << t["fdi"];
  }

  // The half-way iso-surface lies on the true surface: along each point's normal, the
  // threshold crossing nearest the point.
  const auto points = readSurfacePly(out / "true-surface.ply");
  ASSERT_GT(points.size(), 100000u);
  std::vector<double> offsets;
  size_t missed = 0;
  for (size_t p = 0; p < points.size(); p += 7) {
    const Vec3 x = points[p].position, n = points[p].normal;
    std::optional<double> best;
    double previous = trilinear(v, x - n * 0.6);
    for (int q = -29; q <= 30 && !std::isnan(previous); ++q) {
      const double t = q * 0.02, value = trilinear(v, x + n * t);
      if (std::isnan(value)) break;
      if ((previous - threshold) * (value - threshold) <= 0 && previous != value) {
        const double at = t - 0.02 + 0.02 * (previous - threshold) / (previous - value);
        if (!best || std::fabs(at) < std::fabs(*best)) best = at;
      }
      previous = value;
    }
    if (best) offsets.push_back(std::fabs(*best));
    else ++missed;
  }
  ASSERT_GT(offsets.size(), 5000u);
  std::sort(offsets.begin(), offsets.end());
  const double median = offsets[offsets.size() / 2], p95 = offsets[offsets.size() * 95 / 100];
  // No crossing near: contacts and crevices narrower than a voxel, which hold no air a scan could show.
  EXPECT_LT(static_cast<double>(missed) / static_cast<double>(offsets.size() + missed), 0.05);
  std::printf("iso-surface offset from the true surface: median %.3f mm, p95 %.3f mm, no crossing %.1f %%\n", median, p95,
              100.0 * static_cast<double>(missed) / static_cast<double>(offsets.size() + missed));
  EXPECT_LT(median, 0.05) << "p95 " << p95;
  EXPECT_LT(p95, 0.15) << "median " << median;
}

TEST(CrownPhantom, RefusesWhatItCannotBuild) {
  DIVITOR_REQUIRE_REAL_CROWNS(dir);
  testing::TempDir empty("crown-phantom-empty");
  EXPECT_THROW(findCrownFiles(empty.path()), Error);
  CrownPhantomRequest r;
  r.crowns = dir;
  r.pair = true;
  r.gap = 2;  // the arches' tips reach past their occlusal planes
  EXPECT_THROW(layoutCrownExam(r), Error);
  r.gap = 15;
  r.cast.ridgeHeight = 30;
  EXPECT_THROW(layoutCrownExam(r), Error);
}

}  // namespace
}  // namespace divitor::phantom
