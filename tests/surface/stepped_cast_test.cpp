// The surface on casts with steps and gaps (stepped_casts.h): an alveolar ridge of 0-12 mm
// on a horseshoe base under crowns, a plain step, two slabs with a gap, at 0.5 and 0.4 mm
// voxels. A band or cap may not tile across a gap or a step: every case is closed, free of
// self-intersections and within the goal of the true surface in both directions
// (mean <= 0.4 voxel, p99 <= 1 voxel, Hausdorff <= 2 voxels).
//
// With DIVITOR_STEPPED_CASTS_OUT=DIR each case also writes DIR/NAME.nrrd (the volume),
// DIR/NAME-truth.ply (the true surface), DIR/NAME-divitor.stl and a line of
// DIR/cases.jsonl (iso value, time, figures); where DIR/NAME-flying-edges.stl exists (VTK's
// mesh of that volume, from bench/surface) its figures by the same measure join the line.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/image/nrrd.h"
#include "core/mesh/mesh_file.h"
#include "core/mesh/validation.h"
#include "core/surface/volume_surface.h"
#include "tests/surface/stepped_casts.h"

namespace divitor::surface {
namespace {

using testshapes::StepCase;
using testshapes::StepShape;

std::string figures(const testshapes::TwoWay& d) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "{\"meshToTruth\": [%.5f, %.5f, %.5f], \"truthToMesh\": [%.5f, %.5f, %.5f]}", d.meshToTruth.mean,
                d.meshToTruth.p99, d.meshToTruth.max, d.truthToMesh.mean, d.truthToMesh.p99, d.truthToMesh.max);
  return buf;
}

void dump(const StepCase& k, const Volume& volume, const VolumeSurface& s, const testshapes::TwoWay& d,
          const std::vector<phantom::SurfacePoint>& truth) {
  const char* dir = std::getenv("DIVITOR_STEPPED_CASTS_OUT");
  if (!dir) return;
  const std::filesystem::path out(dir);
  std::filesystem::create_directories(out);
  NrrdWriteOptions raw;
  raw.encoding = NrrdEncoding::Raw;
  writeNrrd(volume, out / (k.name() + ".nrrd"), raw);
  phantom::writeSurfacePly(out / (k.name() + "-truth.ply"), truth);
  writeMeshFile(s.mesh, out / (k.name() + "-divitor.stl"));
  std::ofstream f(out / "cases.jsonl", std::ios::app);
  f << "{\"name\": \"" << k.name() << "\", \"voxel\": " << k.voxel << ", \"iso\": " << s.isoValue
    << ", \"seconds\": " << s.contourSeconds + s.surfaceSeconds << ", \"triangles\": " << s.mesh.triangles.size()
    << ", \"divitor\": " << figures(d);
  const std::filesystem::path other = out / (k.name() + "-flying-edges.stl");
  if (std::filesystem::exists(other)) {
    const Mesh fe = readMeshFile(other);
    f << ", \"flyingEdgesTriangles\": " << fe.triangles.size() << ", \"flyingEdges\": " << figures(testshapes::twoWayDistance(fe, truth));
  }
  f << "}\n";
}

void expectGoals(const StepCase& k) {
  const phantom::CastModel cast = testshapes::steppedCast(k);
  const Volume volume = testshapes::voxelisedCast(cast, k);
  VolumeSurfaceOptions options;
  options.threads = 2;
  const VolumeSurface s = surfaceFromVolume(volume, options);
  const MeshReport report = validateMesh(s.mesh);
  const std::vector<phantom::SurfacePoint> truth = phantom::sampleTrueSurface(cast, 0.25);
  const testshapes::TwoWay d = testshapes::twoWayDistance(s.mesh, truth);
  std::printf("%s: triangles %zu; mesh->truth mean %.3f p99 %.3f max %.3f; truth->mesh mean %.3f p99 %.3f max %.3f mm; %s\n",
              k.name().c_str(), s.mesh.triangles.size(), d.meshToTruth.mean, d.meshToTruth.p99, d.meshToTruth.max,
              d.truthToMesh.mean, d.truthToMesh.p99, d.truthToMesh.max, s.stats.summary().c_str());
  for (const auto& note : s.stats.notes) std::printf("  %s\n", note.c_str());
  dump(k, volume, s, d, truth);
  EXPECT_TRUE(report.closed()) << k.name() << "\n" << report.describe();
  EXPECT_TRUE(report.manifold()) << k.name() << "\n" << report.describe();
  EXPECT_TRUE(report.consistentlyOriented()) << k.name() << "\n" << report.describe();
  EXPECT_EQ(report.selfIntersectingPairs.value_or(1), 0u) << k.name() << "\n" << report.describe();
  EXPECT_EQ(report.components, 1u) << k.name() << "\n" << report.describe();
  const double v = k.voxel;
  for (const auto& [dir, w] : {std::pair{"mesh->truth", d.meshToTruth}, std::pair{"truth->mesh", d.truthToMesh}}) {
    EXPECT_LE(w.mean, 0.4 * v) << k.name() << " " << dir;
    EXPECT_LE(w.p99, 1.0 * v) << k.name() << " " << dir;
    EXPECT_LE(w.max, 2.0 * v) << k.name() << " " << dir;
  }
}

// The cast: crowns on a 7 mm ridge above a 10 mm base, 0.5 mm voxels; the ridge
// 0-12 mm high, its step 1-4 mm wide, at both voxel sizes.
class HorseshoeRidge : public ::testing::TestWithParam<std::tuple<double, double, double>> {};
TEST_P(HorseshoeRidge, MeetsTheGoals) {
  const auto [voxel, height, width] = GetParam();
  expectGoals({StepShape::Horseshoe, voxel, height, width});
}
INSTANTIATE_TEST_SUITE_P(Sweep, HorseshoeRidge,
                         ::testing::Combine(::testing::Values(0.5, 0.4), ::testing::Values(0.0, 3.0, 7.0, 12.0),
                                            ::testing::Values(1.0, 3.0)));

// The ridge moved towards the palate: at the front its step is 1.9 × the width on the
// lip's side and 0.1 × on the palate's, on the arms about the width.
class OffsetRidge : public ::testing::TestWithParam<std::tuple<double, double, double>> {};
TEST_P(OffsetRidge, MeetsTheGoals) {
  const auto [voxel, height, width] = GetParam();
  expectGoals({StepShape::OffsetRidge, voxel, height, width});
}
INSTANTIATE_TEST_SUITE_P(Sweep, OffsetRidge,
                         ::testing::Combine(::testing::Values(0.5, 0.4), ::testing::Values(3.0, 12.0), ::testing::Values(2.0, 3.5)));

class PlainStep : public ::testing::TestWithParam<std::tuple<double, double>> {};
TEST_P(PlainStep, MeetsTheGoals) {
  const auto [voxel, width] = GetParam();
  expectGoals({StepShape::RectStep, voxel, 5.0, width});
}
INSTANTIATE_TEST_SUITE_P(Sweep, PlainStep, ::testing::Combine(::testing::Values(0.5, 0.4), ::testing::Values(0.5, 2.0, 6.0)));

class SlabsWithAGap : public ::testing::TestWithParam<std::tuple<StepShape, double, double>> {};
TEST_P(SlabsWithAGap, MeetsTheGoals) {
  const auto [shape, voxel, gap] = GetParam();
  expectGoals({shape, voxel, 5.0, gap});
}
INSTANTIATE_TEST_SUITE_P(Sweep, SlabsWithAGap,
                         ::testing::Combine(::testing::Values(StepShape::GapBelow, StepShape::GapAbove), ::testing::Values(0.5, 0.4),
                                            ::testing::Values(0.7, 1.0, 3.0)));

// Faces exactly on a slice and half-way between two.
class StepPhase : public ::testing::TestWithParam<std::tuple<double, double>> {};
TEST_P(StepPhase, MeetsTheGoals) {
  const auto [voxel, phase] = GetParam();
  expectGoals({StepShape::Horseshoe, voxel, 7.0, 3.0, phase});
}
INSTANTIATE_TEST_SUITE_P(Sweep, StepPhase, ::testing::Combine(::testing::Values(0.5, 0.4), ::testing::Values(0.0, 0.5)));

}  // namespace
}  // namespace divitor::surface
