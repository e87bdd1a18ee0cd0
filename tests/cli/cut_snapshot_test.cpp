// `divitor cut` and `divitor snapshot` end to end on analytic models with known answers:
// a sphere's equatorial section and cap, its silhouette's area and place in the picture;
// bad planes, open models and missing files are clear errors.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

#include "core/mesh/mesh_file.h"
#include "core/mesh/primitives.h"
#include "core/mesh/validation.h"
#include "tests/testing/testing.h"

namespace divitor {
namespace {

namespace fs = std::filesystem;

testing::RunResult divitor(const std::vector<std::string>& args) {
  std::vector<std::string> argv{testing::binaryPath("divitor").string()};
  argv.insert(argv.end(), args.begin(), args.end());
  return testing::run(argv, std::chrono::seconds(120));
}

class CutSnapshot : public ::testing::Test {
 protected:
  void SetUp() override {
    sphere_ = dir_.path() / "sphere.stl";
    writeMeshFile(makeUvSphere({5, -3, 2}, kRadius, 96, 192), sphere_);
  }
  static constexpr double kRadius = 10;
  testing::TempDir dir_{"divitor-cut-test"};
  fs::path sphere_;
};

// Non-background pixels of a snapshot, and the centroid of them.
struct Coverage {
  size_t pixels = 0;
  double cx = 0, cy = 0;
};
Coverage foreground(const fs::path& png, int skipTopRows, int skipBottomRows) {
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
  Coverage c;
  if (img.empty()) return c;
  for (int y = skipTopRows; y < img.rows - skipBottomRows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (p[0] == 255 && p[1] == 255 && p[2] == 255) continue;
      ++c.pixels;
      c.cx += x;
      c.cy += y;
    }
  if (c.pixels) {
    c.cx /= static_cast<double>(c.pixels);
    c.cy /= static_cast<double>(c.pixels);
  }
  return c;
}

TEST_F(CutSnapshot, EquatorialCutOfASphereIsOneClosedCircleAndTheCappedHalfIsClosed) {
  const fs::path out = dir_.path() / "half.stl", csv = dir_.path() / "sections.csv";
  const auto r = divitor({"cut", sphere_.string(), "-o", out.string(), "--axis", "z", "--at", "2", "--keep", "below",
                          "--sections", csv.string(), "--snapshot", (dir_.path() / "cut.png").string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("sections: 1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("section 0: closed"), std::string::npos) << r.out;
  const Mesh half = readMeshFile(out);
  const MeshReport report = validateMesh(half);
  EXPECT_TRUE(report.closed());
  EXPECT_EQ(report.components, 1u);
  for (const auto& v : half.vertices) EXPECT_LE(v.z, 2 + 1e-9);
  // The section polyline lies on the plane, on the sphere's equator; its length is the
  // 192-gon's perimeter.
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "section,closed,point,x_mm,y_mm,z_mm");
  int points = 0;
  while (std::getline(in, line)) {
    double x = 0, y = 0, z = 0;
    int s = 0, i = 0;
    char closed[8] = {};
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%3[^,],%d,%lf,%lf,%lf", &s, closed, &i, &x, &y, &z), 6) << line;
    EXPECT_EQ(std::string(closed), "yes");
    EXPECT_NEAR(z, 2, 1e-9);
    EXPECT_NEAR(std::hypot(x - 5, y + 3), kRadius, 1e-6);
    ++points;
  }
  EXPECT_EQ(points, 192);
  const double perimeter = 192 * 2 * kRadius * std::sin(std::numbers::pi / 192);
  EXPECT_NE(r.out.find("length " + std::to_string(perimeter).substr(0, 5)), std::string::npos) << r.out;
}

TEST_F(CutSnapshot, CutFaceSnapshotShowsTheCapAsADisc) {
  const fs::path png = dir_.path() / "face.png";
  const auto r = divitor({"cut", sphere_.string(), "-o", (dir_.path() / "h.ply").string(), "--plane", "5,-3,2,0,0,1",
                          "--snapshot", png.string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // Seen from above the cut, the kept lower half fills a disc of the sphere's radius: with
  // the default fit (8 % margin of 1024 × 768) the disc spans 0.84 · 768 pixels across.
  const Coverage c = foreground(png, 40, 60);
  const double diameterPx = 0.84 * 768;
  const double expected = std::numbers::pi * diameterPx * diameterPx / 4;
  EXPECT_NEAR(static_cast<double>(c.pixels), expected, 0.03 * expected);
  EXPECT_NEAR(c.cx, 512, 2);
  EXPECT_NEAR(c.cy, 384, 2);
}

TEST_F(CutSnapshot, SnapshotSilhouetteHasTheModelsAreaAtItsScaleAndPlace) {
  const fs::path png = dir_.path() / "s.png";
  const auto r = divitor({"snapshot", sphere_.string(), "-o", png.string(), "--view", "frontal", "--mm-per-pixel", "0.05",
                          "--width", "800", "--height", "600", "--label", "E1"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("frontal: 800x600, 0.0500 mm/pixel"), std::string::npos) << r.out;
  // A 10 mm sphere at 0.05 mm/pixel: a disc of radius 200 pixels in the image centre
  // (the fit centres the model's projection).
  const Coverage c = foreground(png, 30, 60);
  const double expected = std::numbers::pi * 200 * 200;
  EXPECT_NEAR(static_cast<double>(c.pixels), expected, 0.02 * expected);
  EXPECT_NEAR(c.cx, 400, 2);
  EXPECT_NEAR(c.cy, 300, 2);
}

TEST_F(CutSnapshot, AllViewsWriteOnePicturePerView) {
  const auto r = divitor({"snapshot", sphere_.string(), "-o", (dir_.path() / "v.png").string(), "--view", "all"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* v : {"occlusal", "frontal", "left", "right"}) {
    const fs::path png = dir_.path() / (std::string("v-") + v + ".png");
    EXPECT_GT(foreground(png, 40, 60).pixels, 100000u) << png;
  }
}

TEST_F(CutSnapshot, AgainstAnOpposingModelReportsTheContactAndTheClosestApproach) {
  // Two spheres stacked along z, 0.2 mm apart: cut by the plane y = -3 through both centres.
  const fs::path lower = dir_.path() / "lower.stl";
  writeMeshFile(makeUvSphere({5, -3, 2 - 2 * kRadius - 0.2}, kRadius, 96, 192), lower);
  const std::vector<std::string> base{"cut", sphere_.string(), "-o", (dir_.path() / "c.stl").string(), "--axis", "y",
                                      "--at", "-3", "--against", lower.string()};
  auto r = divitor(base);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("(within 0.300 mm): 1\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("closest approach: 0.200 mm, at (5.000, -3.000, -8.000)"), std::string::npos) << r.out;
  auto tight = base;
  tight.insert(tight.end(), {"--contact-tolerance", "0.1"});
  r = divitor(tight);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("(within 0.100 mm): 0\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("closest approach: 0.200 mm"), std::string::npos) << r.out;
}

TEST_F(CutSnapshot, BadPlanesOpenModelsAndMissingFilesAreClearErrors) {
  const std::string s = sphere_.string(), o = (dir_.path() / "o.stl").string();
  struct Case {
    std::vector<std::string> args;
    int exitCode;
    std::string message;
  };
  // An open model: the sphere cut open once.
  const fs::path open = dir_.path() / "open.stl";
  ASSERT_EQ(divitor({"cut", s, "-o", open.string(), "--axis", "z", "--at", "2", "--open"}).exitCode, 0);
  const std::vector<Case> cases{
      {{"cut", s, "-o", o}, 2, "give exactly one of"},
      {{"cut", s, "-o", o, "--midsagittal", "--axis", "x", "--at", "1"}, 2, "give exactly one of"},
      {{"cut", s, "-o", o, "--plane", "1,2,3"}, 2, "expected six numbers"},
      {{"cut", s, "-o", o, "--plane", "1,2,3,0,0,zero"}, 2, "'zero' is not a number"},
      {{"cut", s, "-o", o, "--plane", "1,2,3,0,0,0"}, 2, "the normal is zero"},
      {{"cut", s, "-o", o, "--axis", "w", "--at", "1"}, 2, "expected x, y or z"},
      {{"cut", s, "-o", o, "--axis", "x"}, 2, "needs --at"},
      {{"cut", s, "-o", o, "--axis", "z", "--at", "50", "--keep", "above"}, 1, "leaves nothing"},
      {{"cut", open.string(), "-o", o, "--axis", "z", "--at", "0"}, 1, "not a closed surface"},
      {{"cut", (dir_.path() / "missing.stl").string(), "-o", o, "--midsagittal"}, 1, "missing.stl"},
      {{"snapshot", s, "-o", o, "--view", "top"}, 2, "expected occlusal, frontal"},
      {{"snapshot", s, "-o", (dir_.path() / "x.png").string(), "--width", "3"}, 2, "image size must be within 16..16384"},
      {{"snapshot", (dir_.path() / "missing.ply").string(), "-o", o}, 1, "missing.ply"},
  };
  for (const auto& c : cases) {
    const auto r = divitor(c.args);
    EXPECT_EQ(r.exitCode, c.exitCode) << c.args[0] << " " << c.message << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
  }
  // A truncated STL names the file.
  const fs::path truncated = dir_.path() / "truncated.stl";
  {
    std::ifstream in(sphere_, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  const auto r = divitor({"snapshot", truncated.string(), "-o", (dir_.path() / "t.png").string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("truncated.stl"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace divitor
