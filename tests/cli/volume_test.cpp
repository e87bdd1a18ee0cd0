// `divitor volume` end to end: a phantom series round-trips into NRRD with its geometry
// (the ground truth's air bubbles are found where the volume says), refused series exit
// 1 naming the files, usage errors exit 2.
#include <gtest/gtest.h>

#include <regex>

#include "core/image/nrrd.h"
#include "tests/testing/testing.h"

namespace divitor {
namespace {

namespace fs = std::filesystem;

testing::RunResult divitor(const std::vector<std::string>& args) {
  std::vector<std::string> argv{testing::binaryPath("divitor").string()};
  argv.insert(argv.end(), args.begin(), args.end());
  return testing::run(argv, std::chrono::seconds(300));
}

struct Bubble {
  Vec3 centre;
  double radius;
};

// The bubbles of ground-truth.json: "centre": [x, y, z], "radius": r (patient mm).
std::vector<Bubble> bubbles(const std::string& json) {
  const std::regex re(R"re("centre":\s*\[\s*([-\d.eE+]+),\s*([-\d.eE+]+),\s*([-\d.eE+]+)\s*\],\s*"radius":\s*([-\d.eE+]+))re");
  std::vector<Bubble> out;
  for (std::sregex_iterator it(json.begin(), json.end(), re), end; it != end; ++it)
    out.push_back({{std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3])}, std::stod((*it)[4])});
  return out;
}

// Voxel index of a patient point (axes orthonormal here: no tilt in the phantom).
std::array<int, 3> voxelOf(const Volume& v, Vec3 p) {
  const Vec3 d = p - v.origin;
  std::array<int, 3> ijk{};
  for (int a = 0; a < 3; ++a) ijk[a] = static_cast<int>(std::lround(dot(d, v.axes[a]) / v.spacing[a]));
  return ijk;
}

TEST(VolumeCommand, PhantomSeriesRoundTripsWithItsGeometry) {
  testing::TempDir dir;
  const auto phantom = divitor({"phantom", "--jaw", "maxillary", "--size", "256", "--slices", "60", "--seed", "4",
                                "--threads", "2", "--out", (dir / "ph").string()});
  ASSERT_EQ(phantom.exitCode, 0) << phantom.err;
  const auto r = divitor({"volume", (dir / "ph/maxillary").string(), "-o", (dir / "v.nrrd").string(), "--preview",
                          (dir / "v.png").string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("size: 256 x 256 x 60 voxels"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << "a clean phantom series has no issue:\n" << r.out;
  EXPECT_TRUE(fs::file_size(dir / "v.png") > 100);

  const Volume v = readNrrd(dir / "v.nrrd").volume;
  EXPECT_EQ(v.size, (std::array<int, 3>{256, 256, 60}));
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(v.spacing[a], 0.4, 1e-9);
  // Every trapped bubble big enough to hold a whole voxel is air at its centre, inside plaster.
  int checked = 0;
  for (const Bubble& b : bubbles(testing::readFile(dir / "ph/ground-truth.json"))) {
    const auto ijk = voxelOf(v, b.centre);
    if (b.radius < 0.6 || ijk[0] < 0 || ijk[1] < 0 || ijk[2] < 0 || ijk[0] >= v.size[0] || ijk[1] >= v.size[1] ||
        ijk[2] >= v.size[2])
      continue;
    EXPECT_LT(v.at(ijk[0], ijk[1], ijk[2]), 0) << "bubble at " << b.centre.x << "," << b.centre.y << "," << b.centre.z;
    ++checked;
  }
  EXPECT_GT(checked, 0) << "no bubble inside the volume: the test proves nothing";
  const auto [lo, hi] = std::minmax_element(v.hu.begin(), v.hu.end());
  EXPECT_LT(*lo, -800);  // air
  EXPECT_GT(*hi, 1000);  // plaster and the metal needle
}

TEST(VolumeCommand, RawAndDetachedOutputsReadBackTheSame) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  testing::TempDir dir;
  const std::string series = (data / "ct-headneck-jaw-subset/series").string();
  ASSERT_EQ(divitor({"volume", series, "-o", (dir / "g.nrrd").string()}).exitCode, 0);
  const auto raw = divitor({"volume", series, "-o", (dir / "r.nhdr").string(), "--raw", "--detached", "--threads", "1"});
  ASSERT_EQ(raw.exitCode, 0) << raw.err;
  EXPECT_TRUE(fs::exists(dir / "r.raw"));
  EXPECT_EQ(readNrrd(dir / "g.nrrd").volume.hu, readNrrd(dir / "r.nhdr").volume.hu);
  EXPECT_NE(raw.out.find("warning: mixed-pixel-encoding"), std::string::npos) << raw.out;
}

TEST(VolumeCommand, RefusedSeriesExitsOneNamingTheFiles) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  testing::TempDir dir;
  const auto r = divitor({"volume", (data / "ct-ge-head-gantry-tilt/series-2").string(), "-o", (dir / "v.nrrd").string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("error: uneven-spacing"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("14.dcm"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("warning: gantry-tilt"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "v.nrrd"));

  const auto mixed = divitor({"volume", (data / "ct-philips-head-phantom-5mm").string(), "-o", (dir / "v.nrrd").string()});
  EXPECT_EQ(mixed.exitCode, 1);
  EXPECT_NE(mixed.err.find("mixed-series"), std::string::npos) << mixed.err;
}

TEST(VolumeCommand, UsageErrorsExitTwo) {
  testing::TempDir dir;
  EXPECT_EQ(divitor({"volume"}).exitCode, 2);
  EXPECT_EQ(divitor({"volume", dir.path().string()}).exitCode, 2);  // no -o
  EXPECT_EQ(divitor({"volume", dir.path().string(), "-o", "x.nrrd", "--bogus"}).exitCode, 2);
  EXPECT_EQ(divitor({"volume", dir.path().string(), "-o", "x.nrrd", "--window", "40"}).exitCode, 2);
  EXPECT_EQ(divitor({"volume", dir.path().string(), "-o", "x.nrrd", "--threads", "0"}).exitCode, 2);
  const auto help = divitor({"volume", "--help"});
  EXPECT_EQ(help.exitCode, 0);
  EXPECT_NE(help.out.find("--preview"), std::string::npos);
}

TEST(VolumeCommand, MissingInputExitsOne) {
  testing::TempDir dir;
  const auto r = divitor({"volume", (dir / "absent").string(), "-o", (dir / "v.nrrd").string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find((dir / "absent").string()), std::string::npos) << r.err;
}

}  // namespace
}  // namespace divitor
