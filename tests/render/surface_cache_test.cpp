#include "core/render/surface_cache.h"

#include <gtest/gtest.h>

#include <fstream>
#include <thread>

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

TEST(SurfaceCache, AStoredSurfaceIsFoundWithTheVeryVerticesAndOnlyForItsKey) {
  testing::TempDir dir;
  const SurfaceCache cache(dir.path() / "surfaces");
  const Mesh mesh = tetrahedron();
  cache.store("E1", "maxillary", "k1", mesh, 1234.5678901234567, 3);
  const auto hit = cache.find("E1", "maxillary", "k1");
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
  EXPECT_FALSE(cache.find("E1", "maxillary", "k2"));
  EXPECT_FALSE(cache.find("E1", "mandible", "k1"));
  EXPECT_FALSE(cache.find("E2", "maxillary", "k1"));
  // A new key replaces the arch's old entry.
  cache.store("E1", "maxillary", "k2", mesh, 1, 0);
  EXPECT_TRUE(cache.find("E1", "maxillary", "k2"));
  EXPECT_FALSE(cache.find("E1", "maxillary", "k1"));
  EXPECT_FALSE(fs::exists(dir.path() / "surfaces/E1/maxillary-k1.ply"));
}

TEST(SurfaceCache, ADamagedOrIncompleteEntryIsAMissNotAnError) {
  testing::TempDir dir;
  const SurfaceCache cache(dir.path());
  cache.store("E1", "mandible", "k", tetrahedron(), 1, 0);
  const fs::path ply = dir.path() / "E1/mandible-k.ply", txt = dir.path() / "E1/mandible-k.txt";
  const std::string bytes = testing::readFile(ply);
  testing::writeFile(ply, bytes.substr(0, bytes.size() - 7));  // truncated
  EXPECT_FALSE(cache.find("E1", "mandible", "k"));
  cache.store("E1", "mandible", "k", tetrahedron(), 1, 0);
  ASSERT_TRUE(cache.find("E1", "mandible", "k"));
  const std::string record = testing::readFile(txt);
  testing::writeFile(txt, record.substr(0, record.find("triangles")));  // cut before its last line
  EXPECT_FALSE(cache.find("E1", "mandible", "k"));
  fs::remove(txt);  // the mesh alone is not an entry
  EXPECT_FALSE(cache.find("E1", "mandible", "k"));
}

TEST(SurfaceCache, ADisabledCacheFindsAndStoresNothing) {
  const SurfaceCache cache{fs::path{}};
  EXPECT_FALSE(cache.enabled());
  cache.store("E1", "maxillary", "k", tetrahedron(), 1, 0);
  EXPECT_FALSE(cache.find("E1", "maxillary", "k"));
}

TEST(SurfaceCache, TheKeyChangesWithEveryVoxelGeometryAndSetting) {
  const Volume v = smallVolume();
  const std::string key = surfaceKey(v, "threshold 500");
  EXPECT_EQ(key.size(), 64u);
  EXPECT_EQ(surfaceKey(v, "threshold 500"), key);
  EXPECT_NE(surfaceKey(v, "threshold 501"), key);
  Volume voxel = v;
  voxel.hu[17] += 1;
  EXPECT_NE(surfaceKey(voxel, "threshold 500"), key);
  Volume spacing = v;
  spacing.spacing.z = 1.1000000001;
  EXPECT_NE(surfaceKey(spacing, "threshold 500"), key);
  Volume origin = v;
  origin.origin.x += 0.5;
  EXPECT_NE(surfaceKey(origin, "threshold 500"), key);
  Volume axes = v;
  axes.axes[2] = normalized(Vec3{0, 0.1, 1});
  EXPECT_NE(surfaceKey(axes, "threshold 500"), key);
  Volume size = v;
  size.size = {3, 4, 2};
  EXPECT_NE(surfaceKey(size, "threshold 500"), key);
}

TEST(SurfaceCache, TheProgramIdentityIsTheBuildIdOfThisBinary) {
  const std::string& id = programIdentity();
  ASSERT_EQ(id.rfind("build-id:", 0), 0u) << id;  // Debian's toolchain links a GNU build id
  EXPECT_GE(id.size(), std::string("build-id:").size() + 16);
  EXPECT_EQ(&programIdentity(), &id);
}

TEST(SurfaceCache, EntriesOlderThanTheAgeAreRemoved) {
  testing::TempDir dir;
  const SurfaceCache cache(dir.path());
  cache.store("OLD", "maxillary", "k", tetrahedron(), 1, 0);
  cache.store("NEW", "maxillary", "k", tetrahedron(), 1, 0);
  const auto longAgo = fs::file_time_type::clock::now() - std::chrono::hours(24 * 40);
  for (const auto& f : fs::directory_iterator(dir.path() / "OLD")) fs::last_write_time(f.path(), longAgo);
  EXPECT_EQ(removeStaleSurfaces(dir.path(), std::chrono::hours(24 * 30)), 1);
  EXPECT_FALSE(fs::exists(dir.path() / "OLD"));
  EXPECT_TRUE(cache.find("NEW", "maxillary", "k"));
  EXPECT_EQ(removeStaleSurfaces(dir.path() / "absent", std::chrono::hours(1)), 0);
  EXPECT_EQ(removeStaleSurfaces(dir.path(), std::chrono::seconds(0)), 1) << "the cache turned off empties it";
}

}  // namespace divitor::render
