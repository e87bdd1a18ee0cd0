#include "core/render/stage_cache.h"

#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "core/render/teeth_stage.h"
#include "tests/testing/testing.h"

namespace divitor::render {

namespace fs = std::filesystem;

namespace {

Volume smallVolume() {
  Volume v;
  v.size = {4, 3, 2};
  v.spacing = {0.4, 0.4, 1.1};
  v.origin = {-10, 5, 30};
  v.hu.resize(v.voxelCount());
  for (size_t i = 0; i < v.hu.size(); ++i) v.hu[i] = static_cast<int16_t>(i * 37 - 500);
  return v;
}

Mesh tetrahedron() {
  Mesh m;
  // Coordinates a float could not hold: the cache must give back the very doubles.
  m.vertices = {{0.1, 0.2, 0.3}, {1.0000000001, 0, 0}, {0, 1.0 / 3.0, 0}, {0, 0, 2.718281828459045}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

}  // namespace

TEST(StageCache, AStoredSurfaceIsFoundWithTheVeryVerticesAndOnlyForItsKey) {
  testing::TempDir dir;
  const StageCache cache(dir.path() / "surfaces");
  const Mesh mesh = tetrahedron();
  storeSurface(cache, "E1", "maxillary", "k1", {mesh, 1234.5678901234567, 3});
  const auto hit = findSurface(cache, "E1", "maxillary", "k1");
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->mesh.vertices.size(), mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    EXPECT_EQ(hit->mesh.vertices[i].x, mesh.vertices[i].x);
    EXPECT_EQ(hit->mesh.vertices[i].y, mesh.vertices[i].y);
    EXPECT_EQ(hit->mesh.vertices[i].z, mesh.vertices[i].z);
  }
  EXPECT_EQ(hit->mesh.triangles, mesh.triangles);
  EXPECT_EQ(hit->isoValue, 1234.5678901234567);
  EXPECT_EQ(hit->fallbackSlabs, 3u);
  EXPECT_FALSE(findSurface(cache, "E1", "maxillary", "k2"));
  EXPECT_FALSE(findSurface(cache, "E1", "mandible", "k1"));
  EXPECT_FALSE(findSurface(cache, "E2", "maxillary", "k1"));
  // A new key replaces the arch's old entry.
  storeSurface(cache, "E1", "maxillary", "k2", {mesh, 1, 0});
  EXPECT_TRUE(findSurface(cache, "E1", "maxillary", "k2"));
  EXPECT_FALSE(findSurface(cache, "E1", "maxillary", "k1"));
  EXPECT_FALSE(fs::exists(dir.path() / "surfaces/E1/maxillary-surface-k1.ply"));
}

TEST(StageCache, ADamagedOrIncompleteEntryIsAMissNotAnError) {
  testing::TempDir dir;
  const StageCache cache(dir.path());
  storeSurface(cache, "E1", "mandible", "k", {tetrahedron(), 1, 0});
  const fs::path ply = dir.path() / "E1/mandible-surface-k.ply", txt = dir.path() / "E1/mandible-surface-k.txt";
  const std::string bytes = testing::readFile(ply);
  testing::writeFile(ply, bytes.substr(0, bytes.size() - 7));  // truncated
  EXPECT_FALSE(findSurface(cache, "E1", "mandible", "k"));
  storeSurface(cache, "E1", "mandible", "k", {tetrahedron(), 1, 0});
  ASSERT_TRUE(findSurface(cache, "E1", "mandible", "k"));
  const std::string record = testing::readFile(txt);
  testing::writeFile(txt, record.substr(0, record.find("fallback-slabs")));  // cut before its last line
  EXPECT_FALSE(findSurface(cache, "E1", "mandible", "k"));
  fs::remove(txt);  // the mesh alone is not an entry
  EXPECT_FALSE(findSurface(cache, "E1", "mandible", "k"));
}

TEST(StageCache, ADisabledCacheFindsAndStoresNothing) {
  const StageCache cache{fs::path{}};
  EXPECT_FALSE(cache.enabled());
  storeSurface(cache, "E1", "maxillary", "k", {tetrahedron(), 1, 0});
  EXPECT_FALSE(findSurface(cache, "E1", "maxillary", "k"));
}

TEST(StageCache, TheKeyChangesWithEveryVoxelGeometrySettingAndStage) {
  const Volume v = smallVolume();
  auto keyOf = [](const Volume& volume, std::string_view settings) { return stageKey(volumeDigest(volume), "surface", settings); };
  const std::string key = keyOf(v, "threshold 500");
  EXPECT_EQ(key.size(), 64u);
  EXPECT_EQ(keyOf(v, "threshold 500"), key);
  EXPECT_NE(keyOf(v, "threshold 501"), key);
  EXPECT_NE(stageKey(volumeDigest(v), "teeth", "threshold 500"), key);
  EXPECT_NE(stageKey(volumeDigest(v), "surfacet", "hreshold 500"), key) << "the parts cannot run into each other";
  Volume voxel = v;
  voxel.hu[17] += 1;
  EXPECT_NE(keyOf(voxel, "threshold 500"), key);
  Volume spacing = v;
  spacing.spacing.z = 1.1000000001;
  EXPECT_NE(keyOf(spacing, "threshold 500"), key);
  Volume origin = v;
  origin.origin.x += 0.5;
  EXPECT_NE(keyOf(origin, "threshold 500"), key);
  Volume axes = v;
  axes.axes[2] = normalized(Vec3{0, 0.1, 1});
  EXPECT_NE(keyOf(axes, "threshold 500"), key);
  Volume size = v;
  size.size = {3, 4, 2};
  EXPECT_NE(keyOf(size, "threshold 500"), key);
}

TEST(StageCache, TheProgramIdentityIsTheBuildIdOfThisBinary) {
  const std::string& id = programIdentity();
  ASSERT_EQ(id.rfind("build-id:", 0), 0u) << id;  // Debian's toolchain links a GNU build id
  EXPECT_GE(id.size(), std::string("build-id:").size() + 16);
  EXPECT_EQ(&programIdentity(), &id);
}

TEST(StageCache, EntriesOlderThanTheAgeAreRemoved) {
  testing::TempDir dir;
  const StageCache cache(dir.path());
  storeSurface(cache, "OLD", "maxillary", "k", {tetrahedron(), 1, 0});
  storeSurface(cache, "NEW", "maxillary", "k", {tetrahedron(), 1, 0});
  const auto longAgo = fs::file_time_type::clock::now() - std::chrono::hours(24 * 40);
  for (const auto& f : fs::directory_iterator(dir.path() / "OLD")) fs::last_write_time(f.path(), longAgo);
  EXPECT_EQ(removeStaleEntries(dir.path(), std::chrono::hours(24 * 30)), 1);
  EXPECT_FALSE(fs::exists(dir.path() / "OLD"));
  EXPECT_TRUE(findSurface(cache, "NEW", "maxillary", "k"));
  EXPECT_EQ(removeStaleEntries(dir.path() / "absent", std::chrono::hours(1)), 0);
  EXPECT_EQ(removeStaleEntries(dir.path(), std::chrono::seconds(0)), 1) << "the cache turned off empties it";
}

namespace {

// Two teeth and everything else of ArchTeeth set to values a default would not give.
ArchTeeth twoTeeth() {
  ArchTeeth t;
  t.arch = batch::Arch::Mandible;
  t.attempted = true;
  ortho::TeethResult& r = t.result;
  for (const int fdi : {31, 41}) {
    ortho::ToothMesh tooth{fdi, tetrahedron()};
    for (Vec3& v : tooth.mesh.vertices) v.x += fdi / 7.0;  // not a float
    r.teeth.push_back(tooth);
    r.summary.push_back({fdi, size_t(1000 + fdi), 4, fdi == 31, 20, 60 + fdi, 33, fdi == 41});
  }
  for (const auto& tooth : r.teeth) {
    const auto base = static_cast<uint32_t>(r.model.vertices.size());
    r.model.vertices.insert(r.model.vertices.end(), tooth.mesh.vertices.begin(), tooth.mesh.vertices.end());
    r.model.labels.insert(r.model.labels.end(), tooth.mesh.vertices.size(), tooth.fdi);
    for (const Triangle& tri : tooth.mesh.triangles) r.model.triangles.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
  }
  r.missing = {32, 42};
  r.grid = {{batch::Arch::Mandible, 41, {{31, 10.25, 20.5, 1.0 / 3.0, 7}, {41, 30, 20, 8, 9.75}}}};
  r.proposed = true;
  r.plasterHu = 731;
  r.levels.plasterPixels = {0, 12, 900, 901};
  r.levels.crownStep = -1;
  r.levels.baseEdge = 17;
  r.levels.baseBack = 3;
  r.levels.crownEnd = 80;
  return t;
}

void expectSameTeeth(const ArchTeeth& a, const ArchTeeth& b) {
  EXPECT_EQ(a.arch, b.arch);
  EXPECT_EQ(a.attempted, b.attempted);
  EXPECT_EQ(a.failure, b.failure);
  const auto &x = a.result, &y = b.result;
  ASSERT_EQ(x.teeth.size(), y.teeth.size());
  for (size_t i = 0; i < x.teeth.size(); ++i) {
    EXPECT_EQ(x.teeth[i].fdi, y.teeth[i].fdi);
    ASSERT_EQ(x.teeth[i].mesh.vertices.size(), y.teeth[i].mesh.vertices.size());
    for (size_t v = 0; v < x.teeth[i].mesh.vertices.size(); ++v) {
      EXPECT_EQ(x.teeth[i].mesh.vertices[v].x, y.teeth[i].mesh.vertices[v].x);
      EXPECT_EQ(x.teeth[i].mesh.vertices[v].y, y.teeth[i].mesh.vertices[v].y);
      EXPECT_EQ(x.teeth[i].mesh.vertices[v].z, y.teeth[i].mesh.vertices[v].z);
    }
    EXPECT_EQ(x.teeth[i].mesh.triangles, y.teeth[i].mesh.triangles);
    EXPECT_EQ(x.summary[i].fdi, y.summary[i].fdi);
    EXPECT_EQ(x.summary[i].voxels, y.summary[i].voxels);
    EXPECT_EQ(x.summary[i].triangles, y.summary[i].triangles);
    EXPECT_EQ(x.summary[i].closed, y.summary[i].closed);
    EXPECT_EQ(x.summary[i].firstSlice, y.summary[i].firstSlice);
    EXPECT_EQ(x.summary[i].lastSlice, y.summary[i].lastSlice);
    EXPECT_EQ(x.summary[i].faceSlice, y.summary[i].faceSlice);
    EXPECT_EQ(x.summary[i].reanchored, y.summary[i].reanchored);
  }
  EXPECT_EQ(x.model.triangles, y.model.triangles);
  EXPECT_EQ(x.model.labels, y.model.labels);
  EXPECT_EQ(x.missing, y.missing);
  EXPECT_EQ(x.grid, y.grid);
  EXPECT_EQ(x.proposed, y.proposed);
  EXPECT_EQ(x.plasterHu, y.plasterHu);
  EXPECT_EQ(x.levels.plasterPixels, y.levels.plasterPixels);
  EXPECT_EQ(x.levels.crownStep, y.levels.crownStep);
  EXPECT_EQ(x.levels.baseEdge, y.levels.baseEdge);
  EXPECT_EQ(x.levels.baseBack, y.levels.baseBack);
  EXPECT_EQ(x.levels.crownEnd, y.levels.crownEnd);
}

}  // namespace

// The arch volume and batch twoTeeth() stands for: a proposal on a 64 x 64 x 90 volume.
struct TeethInputs {
  ArchVolume arch;
  batch::RenderBatch batch;
  TeethInputs() {
    arch.arch = batch::Arch::Mandible;
    arch.volume.size = {64, 64, 90};
    arch.volume.spacing = {0.4, 0.4, 0.4};
    arch.volume.hu.assign(arch.volume.voxelCount(), 0);
  }
};
std::string keyOf(std::string_view settings) { return stageKey("digest", "teeth", settings); }

TEST(StageCache, AnArchsTeethComeBackAsTheyWereStoredBesideItsSurface) {
  testing::TempDir dir;
  const StageCache cache(dir.path());
  const TeethInputs in;
  const ArchTeeth teeth = twoTeeth();
  storeSurface(cache, "E1", "mandible", "s", {tetrahedron(), 1, 0});
  storeArchTeeth(cache, "E1", in.arch, in.batch, keyOf, teeth);
  const auto hit = findArchTeeth(cache, "E1", in.arch, in.batch, keyOf);
  ASSERT_TRUE(hit);
  expectSameTeeth(*hit, teeth);
  EXPECT_TRUE(findSurface(cache, "E1", "mandible", "s")) << "the teeth do not replace the surface";
  ArchVolume upper = in.arch;
  upper.arch = batch::Arch::Maxillary;
  EXPECT_FALSE(findArchTeeth(cache, "E1", upper, in.batch, keyOf));
  EXPECT_FALSE(findArchTeeth(cache, "E2", in.arch, in.batch, keyOf));
  batch::RenderBatch threshold = in.batch;
  threshold.segmentation.thresholdHu = 600;
  EXPECT_FALSE(findArchTeeth(cache, "E1", in.arch, threshold, keyOf));
  EXPECT_FALSE(findArchTeeth(cache, "E1", in.arch, in.batch, [](std::string_view s) { return stageKey("other", "teeth", s); }))
      << "other voxels";

  // A failed proposal is kept as such: the same inputs fail the same way.
  ArchTeeth failed;
  failed.arch = batch::Arch::Maxillary;
  failed.attempted = true;
  failed.failure = "no crowns beyond the base\n(two lines)";
  storeArchTeeth(cache, "E1", upper, in.batch, keyOf, failed);
  const auto again = findArchTeeth(cache, "E1", upper, in.batch, keyOf);
  ASSERT_TRUE(again);
  expectSameTeeth(*again, failed);
}

TEST(StageCache, TheProposedGridGivenBackByTheLabReusesTheProposalsTeethAndAnotherGridDoesNot) {
  testing::TempDir dir;
  const StageCache cache(dir.path());
  const TeethInputs in;
  const ArchTeeth proposed = twoTeeth();  // proposed, grid on slice 41
  storeArchTeeth(cache, "E1", in.arch, in.batch, keyOf, proposed);
  batch::RenderBatch given = in.batch;
  given.toothGrid = proposed.result.grid;
  given.toothGrid.push_back({batch::Arch::Maxillary, 12, {{11, 5, 5, 5, 5}}});  // the other arch's grid does not matter
  const auto hit = findArchTeeth(cache, "E1", in.arch, given, keyOf);
  ASSERT_TRUE(hit);
  EXPECT_FALSE(hit->result.proposed) << "the grid is the lab's now";
  ArchTeeth expected = proposed;
  expected.result.proposed = false;
  expectSameTeeth(*hit, expected);

  batch::RenderBatch moved = given;
  moved.toothGrid[0].cells[1].column += 0.5;
  EXPECT_FALSE(findArchTeeth(cache, "E1", in.arch, moved, keyOf));
  batch::RenderBatch fewer = given;
  fewer.toothGrid[0].cells.pop_back();
  EXPECT_FALSE(findArchTeeth(cache, "E1", in.arch, fewer, keyOf));
  // A split series' grid counts slices of the series: slice 41 of the arch is 44 there.
  ArchVolume split = in.arch;
  split.firstSlice = 3;
  EXPECT_FALSE(findArchTeeth(cache, "E1", split, given, keyOf));

  // What a given grid makes is its own entry (and replaces the proposal's).
  ArchTeeth lessTeeth = proposed;
  lessTeeth.result.proposed = false;
  lessTeeth.result.grid = fewer.toothGrid;
  lessTeeth.result.grid.pop_back();
  storeArchTeeth(cache, "E1", in.arch, fewer, keyOf, lessTeeth);
  EXPECT_TRUE(findArchTeeth(cache, "E1", in.arch, fewer, keyOf));
  EXPECT_FALSE(findArchTeeth(cache, "E1", in.arch, in.batch, keyOf));
}

TEST(StageCache, TeethWhoseModelDoesNotMatchTheirRecordAreAMiss) {
  testing::TempDir dir;
  const StageCache cache(dir.path());
  const TeethInputs in;
  ArchTeeth teeth = twoTeeth();
  teeth.result.model.labels[5] = 11;  // a vertex of 41 labelled as another tooth
  storeArchTeeth(cache, "E1", in.arch, in.batch, keyOf, teeth);
  EXPECT_FALSE(findArchTeeth(cache, "E1", in.arch, in.batch, keyOf));
  teeth = twoTeeth();
  teeth.result.model.triangles.push_back({0, 1, 5});  // a triangle joining the two teeth
  storeArchTeeth(cache, "E1", in.arch, in.batch, keyOf, teeth);
  EXPECT_FALSE(findArchTeeth(cache, "E1", in.arch, in.batch, keyOf));
  teeth = twoTeeth();
  storeArchTeeth(cache, "E1", in.arch, in.batch, keyOf, teeth);
  ASSERT_TRUE(findArchTeeth(cache, "E1", in.arch, in.batch, keyOf));
  fs::path txt;
  for (const auto& f : fs::directory_iterator(dir.path() / "E1"))
    if (f.path().extension() == ".txt") txt = f.path();
  const std::string record = testing::readFile(txt);
  testing::writeFile(txt, record.substr(0, record.find("cell 41")));  // cut in the grid
  EXPECT_FALSE(findArchTeeth(cache, "E1", in.arch, in.batch, keyOf));
}

}  // namespace divitor::render
