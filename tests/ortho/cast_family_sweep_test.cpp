// The cast family sweep in the suite (bench/robustness runs hundreds of seeds): the first
// seeds of `divitor phantom --variety`, every cast, box and scan parameter drawn at random,
// through the reference marks, the occlusion and the automatic tooth grid with the teeth
// it segments. Each seed's figures are printed; the assertions are the floors the family
// holds today (README, "Cast family": the goals and where they are not met).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "core/dicom/series.h"
#include "core/error/error.h"
#include "core/mesh/validation.h"
#include "core/ortho/occlusion.h"
#include "core/ortho/reference_marks.h"
#include "core/ortho/tooth_segmentation.h"
#include "core/phantom/cast_variation.h"
#include "core/phantom/phantom_writer.h"
#include "core/surface/volume_surface.h"
#include "tests/testing/testing.h"

namespace divitor::ortho {
namespace {

using nlohmann::json;

Vec3 vec(const json& a) { return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()}; }

struct ArchScore {
  int present = 0, numbered = 0, found = 0, invented = 0;
  int teeth = 0;          // teeth segmented
  int offTheCrowns = 0;   // cells and teeth whose centre lies on no true crown (numbering aside)
};

// The proposal's cells and the segmented teeth against the truth: a cell (or tooth) is
// right when the true tooth nearest its centre in the slice plane has its FDI number.
ArchScore scoreArch(const Volume& volume, const json& cast, batch::Arch arch) {
  std::map<int, Vec3> truth;
  std::map<int, double> reach;  // a crown's footprint reaches at most this far from its centre
  for (const json& t : cast["teeth"]) {
    truth[t["fdi"].get<int>()] = vec(t["centre"]);
    reach[t["fdi"].get<int>()] = std::max(t["mesiodistalWidth"].get<double>(), t["vestibulolingualWidth"].get<double>()) / 2;
  }
  auto onNoCrown = [&](Vec3 p) {
    for (const auto& [fdi, c] : truth)
      if (std::hypot(c.x - p.x, c.y - p.y) <= reach[fdi] + 1.0) return false;
    return true;
  };
  auto nearest = [&](Vec3 p) {
    int best = 0;
    double d = INFINITY;
    for (const auto& [fdi, c] : truth) {
      const double e = std::hypot(c.x - p.x, c.y - p.y);
      if (e < d) d = e, best = fdi;
    }
    return best;
  };
  const TeethResult teeth = segmentTeeth(volume, arch, {});
  ArchScore s;
  s.present = static_cast<int>(truth.size());
  for (const batch::KeyImage& key : teeth.grid)
    for (const batch::ToothCell& cell : key.cells) {
      const Vec3 centre = volume.toPatient(cell.column + cell.width / 2 - 0.5, cell.row + cell.height / 2 - 0.5, key.slice);
      if (nearest(centre) == cell.fdi) ++s.numbered;
      if (!truth.count(cell.fdi)) ++s.invented;
      s.offTheCrowns += onNoCrown(centre);
    }
  s.teeth = static_cast<int>(teeth.teeth.size());
  for (const ToothMesh& t : teeth.teeth) {
    Vec3 c{};
    for (const Vec3& v : t.mesh.vertices) c = c + v;
    c = c / static_cast<double>(t.mesh.vertices.size());
    if (nearest(c) == t.fdi) ++s.found;
    s.offTheCrowns += onNoCrown(c);
  }
  return s;
}

phantom::PhantomRequest varietyRequest(const phantom::Variety& v, const std::filesystem::path& out) {
  phantom::PhantomRequest request;
  request.exam = phantom::varietyExam(v);
  request.noiseSigma = v.scan.noiseHu;
  request.surfaceSpacing = 2;  // the true surface is not used here
  request.out = out;
  return request;
}

TEST(CastFamilySweep, MarksOcclusionAndTeethOnTheFirstSeedsOfTheFamily) {
  double worstOcclusionMm = 0, worstOcclusionDeg = 0, worstNumbered = 1, worstFound = 1;
  int worstSeedMm = 0, worstSeedNumbered = 0, worstSeedFound = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("variety " + std::to_string(seed));
    const phantom::Variety v = phantom::drawVariety(seed);
    testing::TempDir dir("cast-family-sweep");
    const phantom::PhantomRequest request = varietyRequest(v, dir.path());
    phantom::writePhantom(request);
    std::ifstream in(dir.path() / "ground-truth.json");
    const json truth = json::parse(in);
    auto load = [&](const char* f) { return dicom::loadVolume(dicom::assembleSeries(dicom::collectFiles({dir.path() / f}))); };
    const Volume upper = load("maxillary"), lower = load("mandible");

    // Marks and occlusion: every box variation.
    const NeedleMark mu = detectReferenceMarks(upper, batch::Arch::Maxillary, "maxillary")[0];
    const NeedleMark ml = detectReferenceMarks(lower, batch::Arch::Mandible, "mandible")[0];
    const OcclusionCorrection o = computeOcclusion(mu, ml, "exam");
    const Vec3 trueVector = vec(truth["occlusion"]["markVectorMaxillaryMinusMandible"]);
    const double mm = norm(o.errorVector - trueVector);
    const double deg = std::acos(std::min(1.0, dot(normalized(o.errorVector), normalized(trueVector)))) * 180 / M_PI;
    EXPECT_LT(mm, 0.25);
    EXPECT_LT(deg, 0.5);
    if (mm > worstOcclusionMm) worstOcclusionMm = mm, worstSeedMm = static_cast<int>(seed);
    worstOcclusionDeg = std::max(worstOcclusionDeg, deg);

    // The automatic grid and the teeth it segments.
    for (const auto& [arch, name, volume] :
         {std::tuple{batch::Arch::Maxillary, "maxillary", &upper}, std::tuple{batch::Arch::Mandible, "mandible", &lower}}) {
      const json* cast = nullptr;
      for (const json& c : truth["casts"])
        if (c["jaw"] == name) cast = &c;
      ASSERT_NE(cast, nullptr);
      ArchScore s;
      try {
        s = scoreArch(*volume, *cast, arch);
      } catch (const Error& e) {
        ADD_FAILURE() << name << ": " << e.what();
        continue;
      }
      const double numbered = static_cast<double>(s.numbered) / s.present, found = static_cast<double>(s.found) / s.present;
      std::printf("variety %d %s: %d teeth, %d cells numbered right, %d teeth found right, %d cells of absent teeth; "
                  "occlusion off by %.3f mm, %.3f deg\n",
                  static_cast<int>(seed), name, s.present, s.numbered, s.found, s.invented, mm, deg);
      if (numbered < worstNumbered) worstNumbered = numbered, worstSeedNumbered = static_cast<int>(seed);
      if (found < worstFound) worstFound = found, worstSeedFound = static_cast<int>(seed);
      // Floors: most teeth numbered right on every arch of the family (the goal, every
      // tooth, is not met: docs/algorithms.md, "Cast family"). Since the family tips teeth
      // (up to 10 deg), variety 1 maxillary, five tipped front teeth, has 9 of 13 numbered
      // and 8 of 13 found right: the floor is below that, a guard against regressions.
      EXPECT_GE(numbered, 0.6) << name;
      EXPECT_GE(found, 0.6) << name;
    }
  }
  std::printf("sweep worst: occlusion %.3f mm (variety %d), %.3f deg; cells numbered right %.0f %% (variety %d); teeth found "
              "right %.0f %% (variety %d)\n",
              worstOcclusionMm, worstSeedMm, worstOcclusionDeg, 100 * worstNumbered, worstSeedNumbered, 100 * worstFound,
              worstSeedFound);
}

// The later variations end to end, two exams: variety 8 as drawn (third molars, a rounded
// base, metal streaks, tipped crowns) and variety 9 turned into a child's cast
// (deciduous canines and molars in all four quadrants, a trimmed base with heel cuts,
// streaks). Each arch reconstructs closed, its mark and the occlusion are found, and the
// teeth stage puts no cell or tooth where no crown stands, nor more teeth than there are.
TEST(CastFamilySweep, DentitionBaseFormsAndStreaksEndToEnd) {
  phantom::Variety child = phantom::drawVariety(9);
  child.cast.thirdMolars.clear();
  child.cast.deciduous = {53, 54, 55, 63, 64, 65, 73, 74, 75, 83, 84, 85};
  child.cast.baseForm = phantom::BaseForm::Trimmed;
  child.cast.baseEdge = 5;
  child.cast.metalStreakHu = 150;
  child.cast.metalStreakCount = 6;
  for (const phantom::Variety& v : {phantom::drawVariety(8), child}) {
    SCOPED_TRACE("variety " + std::to_string(v.seed));
    testing::TempDir dir("cast-family-forms");
    phantom::writePhantom(varietyRequest(v, dir.path()));
    std::ifstream in(dir.path() / "ground-truth.json");
    const json truth = json::parse(in);
    auto load = [&](const char* f) { return dicom::loadVolume(dicom::assembleSeries(dicom::collectFiles({dir.path() / f}))); };
    const Volume upper = load("maxillary"), lower = load("mandible");
    const NeedleMark mu = detectReferenceMarks(upper, batch::Arch::Maxillary, "maxillary")[0];
    const NeedleMark ml = detectReferenceMarks(lower, batch::Arch::Mandible, "mandible")[0];
    const OcclusionCorrection o = computeOcclusion(mu, ml, "exam");
    EXPECT_LT(norm(o.errorVector - vec(truth["occlusion"]["markVectorMaxillaryMinusMandible"])), 0.25);
    for (const auto& [arch, name, volume] :
         {std::tuple{batch::Arch::Maxillary, "maxillary", &upper}, std::tuple{batch::Arch::Mandible, "mandible", &lower}}) {
      surface::VolumeSurfaceOptions options;
      options.threads = 2;
      const surface::VolumeSurface mesh = surface::surfaceFromVolume(*volume, options);
      const MeshReport report = validateMesh(mesh.mesh);
      EXPECT_TRUE(report.closed()) << name << ": " << report.describe();
      const json* cast = nullptr;
      for (const json& c : truth["casts"])
        if (c["jaw"] == name) cast = &c;
      ASSERT_NE(cast, nullptr);
      const ArchScore s = scoreArch(*volume, *cast, arch);
      std::printf("variety %d %s (new variations): %d teeth, %d segmented, %d cells numbered right, %d teeth found right, "
                  "%d cells or teeth on no crown, %d cells of absent FDI numbers; %s\n",
                  static_cast<int>(v.seed), name, s.present, s.teeth, s.numbered, s.found, s.offTheCrowns, s.invented,
                  report.describe().c_str());
      EXPECT_EQ(s.offTheCrowns, 0) << name;
      EXPECT_LE(s.teeth, s.present) << name;
    }
  }
}

}  // namespace
}  // namespace divitor::ortho
