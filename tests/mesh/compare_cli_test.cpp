// `divitor compare` end to end (test_mesh depends on the divitor binary: tests/CMakeLists.txt).
#include <gtest/gtest.h>

#include <filesystem>

#include "core/mesh/ply.h"
#include "core/mesh/primitives.h"
#include "core/mesh/stl.h"
#include "tests/testing/testing.h"

namespace divitor {
namespace {

TEST(CompareCli, PrintsSymmetricDistances) {
  const auto divitor = testing::binaryPath("divitor");
  testing::TempDir dir;
  writeStl(makeBox({0, 0, 0}, {10, 10, 10}), dir / "a.stl");
  writePly(makeBox({-0.5, -0.5, -0.5}, {10.5, 10.5, 10.5}), dir / "b.ply");
  const auto r = testing::run({divitor.string(), "compare", (dir / "a.stl").string(), (dir / "b.ply").string(), "--samples", "20000"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("A to B: mean 0.5000 mm, p95 0.5000 mm, max 0.5000 mm"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("symmetric mean: 0.5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("symmetric p95: "), std::string::npos);
  EXPECT_NE(r.out.find("symmetric max: 0.8"), std::string::npos) << r.out;  // a grown corner: 0.5·√3
  testing::writeFile(dir / "bad.ply", "ply\nformat ascii 1.0\nelement vertex 99999999\nproperty float x\nend_header\n");
  const auto bad = testing::run({divitor.string(), "compare", (dir / "a.stl").string(), (dir / "bad.ply").string()});
  EXPECT_EQ(bad.exitCode, 1);
  EXPECT_NE(bad.err.find("bad.ply:3"), std::string::npos) << bad.err;
  const auto usage = testing::run({divitor.string(), "compare", (dir / "a.stl").string()});
  EXPECT_EQ(usage.exitCode, 2);
}

}  // namespace
}  // namespace divitor
