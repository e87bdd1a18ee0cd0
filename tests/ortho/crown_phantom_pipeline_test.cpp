// The real-crowns phantom (`divitor phantom --crowns`, ../shared/data/real-crowns-case0)
// through the measurements and the tooth segmentation:
//  - its ground truth agrees with measureArch on the true crowns (cut at their gum level)
//    in the cusp-tip occlusal frame: two implementations of the README's definitions;
//  - a grid built from the ground truth (each crown's section on one key slice) finds every
//    tooth once;
//  - the proposed grid finds every tooth once, where its crown is;
//  - with that grid every segmented width is within the goal (0.3 mm), but for one lower
//    incisor whose gum line stands below its neighbour's (named below with the cause).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

#include "core/mesh/plane_cut.h"
#include "core/ortho/measurements.h"
#include "core/ortho/tooth_segmentation.h"
#include "core/phantom/crown_phantom.h"
#include "tests/testing/real_crowns.h"
#include "tests/testing/testing.h"

namespace divitor::ortho {
namespace {

namespace fs = std::filesystem;
using phantom::CrownCast;
using phantom::CrownTruth;
using phantom::Jaw;
using phantom::PlacedCrownCast;

batch::Arch archOf(Jaw jaw) { return jaw == Jaw::Maxillary ? batch::Arch::Maxillary : batch::Arch::Mandible; }

struct ScannedArch {
  PlacedCrownCast cast;
  Volume volume;
};

// Both arches, tilted and shifted on the bed, voxelised as `divitor phantom --crowns --pair` does.
const std::vector<ScannedArch>& scanned(const fs::path& dir) {
  static std::vector<ScannedArch> arches = [&] {
    phantom::CrownPhantomRequest r;
    r.crowns = dir;
    r.pair = true;
    r.tiltX = 1.5;
    r.tiltY = -1;
    r.shiftX = 2;
    const phantom::CrownExam exam = phantom::layoutCrownExam(r);
    std::vector<ScannedArch> out;
    for (const PlacedCrownCast& pc : exam.casts) {
      std::vector<Mesh> placed;
      for (const Mesh* m : pc.cast.solids()) {
        placed.push_back(*m);
        for (Vec3& v : placed.back().vertices) v = pc.toPatient.apply(v);
      }
      std::vector<const Mesh*> solids;
      for (const Mesh& m : placed) solids.push_back(&m);
      phantom::MeshVoxeliseOptions vox;
      vox.noiseLabel = pc.folder;
      vox.threads = 2;
      out.push_back({pc, phantom::voxeliseMeshes(pc.grid, solids, vox)});
    }
    return out;
  }();
  return arches;
}

Mesh inPatient(const Mesh& m, const phantom::RigidTransform& t) {
  Mesh out = m;
  for (Vec3& v : out.vertices) v = t.apply(v);
  return out;
}

// The crowns as they stand out of the plaster, closed by their cut at the gum level, in the patient frame.
std::vector<ToothMesh> trueCrowns(const PlacedCrownCast& pc) {
  std::vector<ToothMesh> teeth;
  for (const CrownTruth& t : pc.cast.teeth) {
    const PlaneCut cut = cutByPlane(t.mesh, Plane{{0, 0, t.gumLevel}, Vec3{0, 0, -pc.cast.up}}, true);
    teeth.push_back({t.fdi, inPatient(cut.kept, pc.toPatient)});
  }
  return teeth;
}

// One key image at the crowns' mean mid height; each cell the crown's section there plus 0.4 mm.
batch::KeyImage truthGrid(const ScannedArch& a) {
  const PlacedCrownCast& pc = a.cast;
  const phantom::AxialGrid& g = pc.grid;
  double z = 0;
  for (const CrownTruth& t : pc.cast.teeth) z += pc.toPatient.apply((t.cervicalPoint + t.highestPoint) * 0.5).z;
  z /= static_cast<double>(pc.cast.teeth.size());
  batch::KeyImage key;
  key.role = archOf(pc.cast.jaw);
  key.slice = static_cast<int>(std::lround((z - g.origin.z) / g.sliceSpacing));
  const double zk = g.origin.z + key.slice * g.sliceSpacing, margin = 0.4;
  for (const CrownTruth& t : pc.cast.teeth) {
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (const Vec3& v : t.visible.vertices) {
      const Vec3 p = pc.toPatient.apply(v);
      if (std::fabs(p.z - zk) > std::max(0.3, g.sliceSpacing / 2)) continue;
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    }
    EXPECT_LT(x0, x1) << "tooth " << t.fdi << " does not cross the key slice";
    const double c0 = std::floor((x0 - margin - g.origin.x) / g.pixelSpacing), r0 = std::floor((y0 - margin - g.origin.y) / g.pixelSpacing);
    const double c1 = std::ceil((x1 + margin - g.origin.x) / g.pixelSpacing), r1 = std::ceil((y1 + margin - g.origin.y) / g.pixelSpacing);
    key.cells.push_back({t.fdi, c0, r0, c1 - c0 + 1, r1 - r0 + 1});
  }
  return key;
}

double value(const ArchMeasurements& m, const std::string& name, int fdi = 0) {
  const Measurement* x = m.find(name, fdi);
  return x && x->value ? *x->value : NAN;
}

TEST(CrownPhantomTruth, AgreesWithMeasureArchOnTheTrueCrowns) {
  DIVITOR_REQUIRE_REAL_CROWNS(dir);
  for (const ScannedArch& a : scanned(dir)) {
    const PlacedCrownCast& pc = a.cast;
    MeasureOptions options;
    options.occlusalAxis = pc.toPatient.applyToVector({0, 0, pc.cast.up});
    const ArchMeasurements m = measureArch(trueCrowns(pc), archOf(pc.cast.jaw), options);
    const ArchMeasurements own = measureArch(trueCrowns(pc), archOf(pc.cast.jaw));
    std::printf("%s: measure's own occlusal axis leans %.2f deg from the cusp-tip plane's\n", phantom::jawName(pc.cast.jaw),
                std::acos(std::min(1.0, std::fabs(dot(own.axis.crown, *options.occlusalAxis)))) * 180 / std::numbers::pi);
    double worstOwn = 0, worstHeight = 0;
    for (const CrownTruth& t : pc.cast.teeth) {
      EXPECT_NEAR(value(m, "mesiodistal-width", t.fdi), t.mesiodistal, 0.05) << t.fdi;
      EXPECT_NEAR(value(m, "vestibulolingual-width", t.fdi), t.vestibulolingual, 0.05) << t.fdi;
      // measureArch's cervical point also averages the crown's undercut (faces turned down
      // within 1.5 mm of its lowest point), not only the cut face the README names: on real
      // crowns that bulge above the gum it stands 0.1-0.5 mm higher.
      const double height = value(m, "crown-height", t.fdi);
      worstHeight = std::max(worstHeight, t.crownHeight - height);
      EXPECT_GE(t.crownHeight - height, -0.05) << t.fdi;
      EXPECT_LE(t.crownHeight - height, 0.6) << t.fdi;
      worstOwn = std::max({worstOwn, std::fabs(value(own, "mesiodistal-width", t.fdi) - t.mesiodistal),
                           std::fabs(value(own, "vestibulolingual-width", t.fdi) - t.vestibulolingual)});
    }
    std::printf("  in measure's own frame the widths differ from the truth by up to %.2f mm; with the cusp-tip axis its crown heights are up "
                "to %.2f mm shorter\n", worstOwn, worstHeight);
    const bool upper = pc.cast.jaw == Jaw::Maxillary;
    const CrownTruth *c1 = pc.cast.tooth(upper ? 13 : 43), *c2 = pc.cast.tooth(upper ? 23 : 33);
    const CrownTruth *m1 = pc.cast.tooth(upper ? 16 : 46), *m2 = pc.cast.tooth(upper ? 26 : 36);
    // Cusp tips: the summit's faces are chosen by centroid here, clipped there (0.06 mm apart on 16-26).
    EXPECT_NEAR(value(m, "inter-canine-width"), norm(c1->highestPoint - c2->highestPoint), 0.1);
    EXPECT_NEAR(value(m, "inter-molar-width"), norm(*m1->mesiobuccalCuspTip - *m2->mesiobuccalCuspTip), 0.1);
  }
}

// The arch's teeth segmented with the grid placed from the truth.
TeethResult segmentWithTruthGrid(const ScannedArch& a) {
  TeethOptions options;
  options.threads = 2;
  return segmentTeeth(a.volume, archOf(a.cast.cast.jaw), {truthGrid(a)}, options);
}

TEST(CrownPhantomTeeth, GroundTruthGridFindsEveryToothOnce) {
  DIVITOR_REQUIRE_REAL_CROWNS(dir);
  for (const ScannedArch& a : scanned(dir)) {
    const PlacedCrownCast& pc = a.cast;
    const TeethResult r = segmentWithTruthGrid(a);
    EXPECT_TRUE(r.missing.empty());
    ASSERT_EQ(r.teeth.size(), pc.cast.teeth.size()) << phantom::jawName(pc.cast.jaw);
    for (size_t i = 0; i < r.teeth.size(); ++i) {
      const int fdi = r.teeth[i].fdi;
      const CrownTruth* t = pc.cast.tooth(fdi);
      ASSERT_NE(t, nullptr) << fdi;
      EXPECT_TRUE(r.summary[i].closed) << fdi;
    }
  }
}

// A width the segmentation does not bring within the goal yet, and how far it may be off.
struct KnownShortfall {
  int fdi;
  const char* width;
  double floor;  // mm: today's error and a little, a guard against regressions
};

// The goals on real crowns, for the segmentation and measurements (in the cusp frame, as
// the truth), 0.4 mm voxels, ridge 5 mm, base 12 mm, the ground-truth grid. Each crown
// whole at the gum line: the lower incisors and canines, widest there (their lingual foot),
// were 1.0-1.9 mm short in vestibulolingual width before the labelling followed a crown out
// of its cell and the cervical band let a free flank widen down to the gum; 26 was 0.49 mm
// long (a separating plane square to the line between the crowns, 21 deg off the contact).
// Not met: 32 (-0.46 mm), whose gum stands 1.2 mm below 31's, where the ridge rises between
// the teeth: the base face is found where that ridge first touches the crown (20 % of its
// outline touches plaster it may not claim), 2 slices above the gum beside it, and the
// crown's widest section, at the gum line, is cut off (42, 1.8 mm below 41, loses one slice:
// -0.16 mm).
TEST(CrownPhantomTeeth, SegmentedWidthsWithinGoals) {
  DIVITOR_REQUIRE_REAL_CROWNS(dir);
  const KnownShortfall known[] = {{32, "vestibulolingual", 0.6}};
  auto bound = [&](int fdi, const char* width) {
    for (const KnownShortfall& k : known)
      if (k.fdi == fdi && std::string(k.width) == width) return k.floor;
    return 0.3;
  };
  for (const ScannedArch& a : scanned(dir)) {
    const PlacedCrownCast& pc = a.cast;
    const TeethResult r = segmentWithTruthGrid(a);
    ASSERT_EQ(r.teeth.size(), pc.cast.teeth.size()) << phantom::jawName(pc.cast.jaw);
    for (const ToothMesh& tooth : r.teeth)  // the tooth is where its crown is
      EXPECT_LT(norm(meshCentroid(tooth.mesh) - pc.toPatient.apply(pc.cast.tooth(tooth.fdi)->centre)), 1.5) << tooth.fdi;
    const ArchMeasurements m = measureArch(r.teeth, archOf(pc.cast.jaw));
    std::printf("%s  FDI   MD true  err    VL true  err\n", phantom::jawName(pc.cast.jaw));
    for (const CrownTruth& t : pc.cast.teeth) {
      const double md = value(m, "mesiodistal-width", t.fdi) - t.mesiodistal;
      const double vl = value(m, "vestibulolingual-width", t.fdi) - t.vestibulolingual;
      std::printf("           %d  %6.2f %+6.2f  %6.2f %+6.2f\n", t.fdi, t.mesiodistal, md, t.vestibulolingual, vl);
      EXPECT_LE(std::fabs(md), bound(t.fdi, "mesiodistal")) << t.fdi;
      EXPECT_LE(std::fabs(vl), bound(t.fdi, "vestibulolingual")) << t.fdi;
    }
  }
}

// The proposed grid on real crowns (5-15 % larger than the tooth-size tables: numbered at
// the dentition's own size scale): one cell per crown, numbered right, every tooth found.
TEST(CrownPhantomTeeth, ProposalFindsEveryTooth) {
  DIVITOR_REQUIRE_REAL_CROWNS(dir);
  for (const ScannedArch& a : scanned(dir)) {
    const PlacedCrownCast& pc = a.cast;
    TeethOptions options;
    options.threads = 2;
    const TeethResult r = segmentTeeth(a.volume, archOf(pc.cast.jaw), {}, options);
    EXPECT_TRUE(r.missing.empty()) << phantom::jawName(pc.cast.jaw);
    EXPECT_EQ(r.teeth.size(), pc.cast.teeth.size()) << phantom::jawName(pc.cast.jaw);
    ASSERT_EQ(r.grid.size(), 1u);
    const batch::KeyImage& key = r.grid[0];
    EXPECT_EQ(key.cells.size(), pc.cast.teeth.size());
    for (const batch::ToothCell& cell : key.cells) {  // numbered as the true crown nearest its centre
      const Vec3 c = a.volume.toPatient(cell.column + cell.width / 2 - 0.5, cell.row + cell.height / 2 - 0.5, key.slice);
      int nearest = 0;
      double best = INFINITY;
      for (const CrownTruth& t : pc.cast.teeth) {
        const Vec3 p = pc.toPatient.apply(t.centre);
        if (std::hypot(p.x - c.x, p.y - c.y) < best) best = std::hypot(p.x - c.x, p.y - c.y), nearest = t.fdi;
      }
      EXPECT_EQ(cell.fdi, nearest);
    }
  }
}

}  // namespace
}  // namespace divitor::ortho
