// The contour surface on seeded casts of the family (`divitor phantom --pair --variety
// SEED`) that crossed themselves before bands were untangled (band_tiling.h untangle):
// closed, and no self-intersecting face pair. bench/robustness --only surface sweeps many
// more seeds with the distances.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/dicom/series.h"
#include "core/mesh/validation.h"
#include "core/phantom/cast_variation.h"
#include "core/phantom/phantom_writer.h"
#include "core/surface/volume_surface.h"
#include "tests/testing/testing.h"

namespace divitor::surface {
namespace {

// One arch of a variety, reconstructed at the phantom's threshold as bench/robustness does.
void expectClosedWithoutSelfIntersection(uint64_t seed, const char* jaw) {
  SCOPED_TRACE("variety " + std::to_string(seed) + " " + jaw);
  const phantom::Variety v = phantom::drawVariety(seed);
  testing::TempDir dir("cast-family-surface");
  phantom::PhantomRequest request;
  request.exam = phantom::varietyExam(v);
  request.noiseSigma = v.scan.noiseHu;
  request.surfaceSpacing = 2;  // the true surface is not used here
  request.out = dir.path();
  phantom::writePhantom(request);
  std::ifstream in(dir.path() / "ground-truth.json");
  const nlohmann::json truth = nlohmann::json::parse(in);
  const Volume volume = dicom::loadVolume(dicom::assembleSeries(dicom::collectFiles({dir.path() / jaw})));
  VolumeSurfaceOptions options;
  options.contours.thresholdHu = truth["hu"]["threshold"].get<double>();
  const VolumeSurface s = surfaceFromVolume(volume, options);
  ValidationOptions vo;
  vo.checkSelfIntersections = true;
  const MeshReport r = validateMesh(s.mesh, vo);
  std::printf("variety %llu %s: %zu triangles; %s\n", static_cast<unsigned long long>(seed), jaw, s.mesh.triangles.size(),
              s.stats.summary().c_str());
  EXPECT_TRUE(r.closed() && r.manifold() && r.consistentlyOriented()) << r.describe();
  EXPECT_EQ(r.selfIntersectingPairs.value_or(1), 0u) << r.describe();
}

// Before: 4 pairs (a minimal-area band that folded replaced a clean adaptive one).
TEST(CastFamilySurface, Variety3MaxillaryDoesNotCrossItself) { expectClosedWithoutSelfIntersection(3, "maxillary"); }
// Before: 3 pairs (a band folding under both tilings, untangled now).
TEST(CastFamilySurface, Variety8MaxillaryDoesNotCrossItself) { expectClosedWithoutSelfIntersection(8, "maxillary"); }

}  // namespace
}  // namespace divitor::surface
