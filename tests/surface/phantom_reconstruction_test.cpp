// Scoring against the phantom's true surface: the acceptance test of the reconstruction.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/dicom/series.h"
#include "core/mesh/mesh_file.h"
#include "core/mesh/surface_distance.h"
#include "core/mesh/validation.h"
#include "core/phantom/phantom_writer.h"
#include "core/surface/volume_surface.h"
#include "tests/testing/testing.h"

namespace divitor::surface {
namespace {

struct Scored {
  VolumeSurface surface;
  MeshReport report;
  SurfaceDistance distance;
  double voxel = 0;
};

Scored reconstructPhantom(phantom::Jaw jaw, double tiltX, int size = 256, uint64_t seed = 1, double tiltY = 0) {
  testing::TempDir dir("divitor-phantom-recon");
  phantom::PhantomRequest request;
  request.exam.jaw = jaw;
  request.exam.tiltX = tiltX;
  request.exam.tiltY = tiltY;
  request.exam.size = size;
  request.exam.seed = seed;
  request.out = dir.path();
  const phantom::PhantomReport written = phantom::writePhantom(request);
  const auto series = dicom::assembleSeries(dicom::collectFiles({written.seriesFolders.at(0)}));
  EXPECT_TRUE(series.ok()) << series.errorSummary();
  const Volume volume = dicom::loadVolume(series);
  Scored s;
  s.voxel = volume.spacing.x;
  s.surface = surfaceFromVolume(volume);  // automatic threshold: between the air and plaster peaks
  s.report = validateMesh(s.surface.mesh);
  s.distance = surfaceDistance(s.surface.mesh, readSurfaceFile(dir / "true-surface.ply"));
  std::printf("triangles %zu, mean %.4f mm, p95 %.4f mm, max %.4f mm; %s\n", s.surface.mesh.triangles.size(),
              s.distance.symmetric.mean, s.distance.symmetric.p95, s.distance.symmetric.max, s.surface.stats.summary().c_str());
  return s;
}

// Closed, oriented, one cast and its needle, and no worse than a looser bound (the goal
// itself is checked below).
void expectClosedAndClose(const Scored& s) {
  EXPECT_TRUE(s.report.closed()) << s.report.describe();
  EXPECT_TRUE(s.report.manifold()) << s.report.describe();
  EXPECT_TRUE(s.report.consistentlyOriented()) << s.report.describe();
  EXPECT_GT(s.report.volume, 0);
  EXPECT_EQ(s.surface.stats.unresolved, 0u) << s.surface.stats.summary();
  // One cast and its needle mark; no component for the trapped air bubbles.
  EXPECT_LE(s.report.components, 2u) << s.report.describe();
  EXPECT_LE(s.distance.symmetric.mean, 0.6 * s.voxel);
  EXPECT_LE(s.distance.symmetric.p95, 2.5 * s.voxel);
}

// The goal: mean symmetric distance <= 0.4 voxel, 95th percentile <= 1 voxel, no
// self-intersection.
void expectAccuracyGoal(const Scored& s) {
  EXPECT_LE(s.distance.symmetric.mean, 0.4 * s.voxel);
  EXPECT_LE(s.distance.symmetric.p95, 1.0 * s.voxel);
}
void expectNoSelfIntersection(const Scored& s) {
  EXPECT_EQ(s.report.selfIntersectingPairs.value_or(1), 0u) << s.report.describe();
}

TEST(PhantomReconstruction, MaxillaryIsClosedAndClose) { expectClosedAndClose(reconstructPhantom(phantom::Jaw::Maxillary, 0)); }
TEST(PhantomReconstruction, MandibleIsClosedAndClose) { expectClosedAndClose(reconstructPhantom(phantom::Jaw::Mandible, 0)); }
TEST(PhantomReconstruction, TiltedBoxIsClosedAndClose) { expectClosedAndClose(reconstructPhantom(phantom::Jaw::Maxillary, 6)); }
TEST(PhantomReconstruction, MaxillaryMeetsTheAccuracyGoal) {
  const Scored s = reconstructPhantom(phantom::Jaw::Maxillary, 0);
  expectAccuracyGoal(s);
  expectNoSelfIntersection(s);
}
TEST(PhantomReconstruction, MandibleMeetsTheDistanceGoal) { expectAccuracyGoal(reconstructPhantom(phantom::Jaw::Mandible, 0)); }
TEST(PhantomReconstruction, TiltedBoxMeetsTheDistanceGoal) { expectAccuracyGoal(reconstructPhantom(phantom::Jaw::Maxillary, 6)); }
// The mandible had 14 self-intersecting face pairs, all in one band whose walk lagged
// behind a slit and cavity of the upper contour (band_tiling.h re-tiles it); the tilted
// box 5, in the band of a merge part with a needle at a grazing chord (chordInside).
TEST(PhantomReconstruction, MandibleHasNoSelfIntersection) { expectNoSelfIntersection(reconstructPhantom(phantom::Jaw::Mandible, 0)); }
TEST(PhantomReconstruction, TiltedBoxHasNoSelfIntersection) {
  expectNoSelfIntersection(reconstructPhantom(phantom::Jaw::Maxillary, 6));
}

// At a few tilts one slice ends a base face across a long straight gap between two
// children (mandible −8°: the base's front under the incisors; maxillary 3°: a merge), and
// the only clean division chord ends far outside the region around their closest points:
// the search there took a short chord through both children (242 and 73 pairs, mean 0.20
// and 0.31 voxel) until the strict passes also weighed the chords through that region.
void expectAllGoals(const Scored& s) {
  expectClosedAndClose(s);
  expectAccuracyGoal(s);
  expectNoSelfIntersection(s);
}
TEST(PhantomReconstruction, MandibleTiltedMinus8MeetsAllGoals) { expectAllGoals(reconstructPhantom(phantom::Jaw::Mandible, -8)); }
TEST(PhantomReconstruction, MaxillaryTilted3MeetsAllGoals) { expectAllGoals(reconstructPhantom(phantom::Jaw::Maxillary, 3)); }
// Mandible at 4°: a molar's cusp parts from the crown bulging past every straight chord
// (the division was unresolved, both sides capped: 352 pairs, not closed); its children lie
// inside the father, so a stepped ring resolves it. At 4° and 6° a pit of the base lives in
// one slice and the outer band leans over it: its lifted caps crossed the band (121 and 83
// pairs) and are now lowered until they clear it.
TEST(PhantomReconstruction, MandibleTilted4MeetsAllGoals) { expectAllGoals(reconstructPhantom(phantom::Jaw::Mandible, 4)); }
TEST(PhantomReconstruction, MandibleTilted6MeetsAllGoals) { expectAllGoals(reconstructPhantom(phantom::Jaw::Mandible, 6)); }
// Seed 2 at 6°: a one-slice pit with no face offset on either side had both caps on its
// layer (43 non-manifold edges, 44 pairs); a top cap without a face offset is lifted a little.
TEST(PhantomReconstruction, MandibleTilted6Seed2MeetsAllGoals) {
  expectAllGoals(reconstructPhantom(phantom::Jaw::Mandible, 6, 256, 2));
}
// At ±3° a cusp's division found a chord, but the two parts' bands crossed (6 and 7 pairs):
// a division whose bands cross is replaced by the stepped ring.
TEST(PhantomReconstruction, MandibleTilted3MeetsAllGoals) { expectAllGoals(reconstructPhantom(phantom::Jaw::Mandible, 3)); }
// Maxillary at −8° (and −3°): one base band folded in both the adaptive and the windowed
// minimal-area tiling (3 pairs each); a few other starts on P find one that does not fold.
TEST(PhantomReconstruction, MaxillaryTiltedMinus8MeetsAllGoals) {
  expectAllGoals(reconstructPhantom(phantom::Jaw::Maxillary, -8));
}
// Maxillary tilted ±6° about y: beside the arch a strip of base parts from it along a gap
// that runs up the strip and turns along the arch, and merges back within one slice; no
// straight chord separates them, the last pass cut the strip across (48 pairs at −6°). A
// cut bent once in the gap separates them. At +6° also the outer band, growing the strip
// by a long pocket, lagged across a knob's band beside it without folding on itself (36
// pairs); it is tiled again by minimal area.
TEST(PhantomReconstruction, MaxillaryTiltedYMinus6MeetsAllGoals) {
  expectAllGoals(reconstructPhantom(phantom::Jaw::Maxillary, 0, 256, 1, -6));
}
TEST(PhantomReconstruction, MaxillaryTiltedY6MeetsAllGoals) {
  expectAllGoals(reconstructPhantom(phantom::Jaw::Maxillary, 0, 256, 1, 6));
}
// At −8° the strip merges along a bent cut whose legs hug a bulge of the arch's contour;
// the strip's band lagged across the strip into a fan over the arch's band (51 pairs, no
// fold). A division part's band is relieved like a one-to-one band: tiled by minimal area.
TEST(PhantomReconstruction, MaxillaryTiltedYMinus8MeetsAllGoals) {
  expectAllGoals(reconstructPhantom(phantom::Jaw::Maxillary, 0, 256, 1, -8));
}
// At +8° a 1.6 mm crumb of base merges with an arm's end across a 0.07 mm gap, in the
// strip the face grows beside the arm; no cut with one bend goes round the crumb, and the
// last pass cut through both, giving the crumb the arm's end: the two bands crossed (81
// pairs). A division whose bands cross takes the intermediate contour where its bands do not.
TEST(PhantomReconstruction, MaxillaryTiltedY8MeetsAllGoals) {
  expectAllGoals(reconstructPhantom(phantom::Jaw::Maxillary, 0, 256, 1, 8));
}
// Mandible tilted −6° about y: where the slices sweep across the base's flat end, a base
// contour's wall moves out 3.8 mm in one slab and its arm reaches 10 mm further; the walk
// waited at the foot of the new wall while the lower contour ran round its arm and back,
// then caught up in two fans across the gap (6 times the minimal area, no fold: mean 0.61,
// p95 1.31 voxel; at −3° several such bands, up to 13 times: mean 2.5, p95 19 voxel). A band
// many times the minimal-area band is tiled again by minimal area.
TEST(PhantomReconstruction, MandibleTiltedYMinus6MeetsAllGoals) {
  expectAllGoals(reconstructPhantom(phantom::Jaw::Mandible, 0, 256, 1, -6));
}
TEST(PhantomReconstruction, MandibleTiltedYMinus3MeetsAllGoals) {
  expectAllGoals(reconstructPhantom(phantom::Jaw::Mandible, 0, 256, 1, -3));
}
// At −8° a 1.6 mm crumb of base parts from an arm's end across a 0.14 mm gap; the bent cut
// runs through the gap, and the arm's band, rising from it within 0.01 mm of the crumb's
// wall, crossed that wall (4 pairs) with no leaning triangle. A division part's band is
// tested whole and tiled again by minimal area where it meets another band.
TEST(PhantomReconstruction, MandibleTiltedYMinus8MeetsAllGoals) {
  expectAllGoals(reconstructPhantom(phantom::Jaw::Mandible, 0, 256, 1, -8));
}
// At 512² the front strip of the tilted maxillary parts from the incisors along a 25 mm
// gap: the strict chords of the growing regions spent the division's budget before the one
// through the gap was weighed, and the merge was unresolved (1000+ pairs, 3 components,
// 2-3 s); the chords through the gap now have a budget of their own (about 8 s here).
TEST(PhantomReconstruction, MaxillaryTilted6At512MeetsAllGoals) {
  expectAllGoals(reconstructPhantom(phantom::Jaw::Maxillary, 6, 512));
}

}  // namespace
}  // namespace divitor::surface
