// `divitor phantom` as the operator runs it: exit codes and messages.
#include <gtest/gtest.h>

#include <fstream>

#include "tests/testing/testing.h"

namespace divitor {
namespace {

testing::RunResult phantom(std::vector<std::string> args) {
  args.insert(args.begin(), {testing::binaryPath("divitor").string(), "phantom"});
  return testing::run(args, std::chrono::seconds(300));
}

TEST(PhantomCli, WritesASeriesGroundTruthAndTrueSurface) {
  testing::TempDir dir;
  const auto r = phantom({"--jaw", "mandible", "--slices", "8", "--seed", "2", "--out", dir.path().string()});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "mandible" / "CT0008.dcm"));
  EXPECT_TRUE(std::filesystem::exists(dir / "ground-truth.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "true-surface.ply"));
  EXPECT_NE(r.err.find("short-stack"), std::string::npos);  // 8 slices do not cover the cast
}

TEST(PhantomCli, PairWritesTwoSeriesAndTwoSurfaces) {
  testing::TempDir dir;
  const auto r = phantom({"--pair", "--slices", "4", "--tilt-x", "1", "--shift-y", "3", "--transfer-syntax", "rle",
                          "--out", dir.path().string()});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "maxillary" / "CT0004.dcm"));
  EXPECT_TRUE(std::filesystem::exists(dir / "mandible" / "CT0004.dcm"));
  EXPECT_TRUE(std::filesystem::exists(dir / "maxillary-true-surface.ply"));
  EXPECT_TRUE(std::filesystem::exists(dir / "mandible-true-surface.ply"));
}

TEST(PhantomCli, BadOptionsExitTwoWithAMessageNamingThem) {
  testing::TempDir dir;
  const std::string out = dir.path().string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--jaw", "maxillary", "--size", "300", "--out", out}, "--size"},
      {{"--jaw", "maxillary", "--slices", "0", "--out", out}, "--slices"},
      {{"--jaw", "maxillary", "--spacing", "-0.4", "--out", out}, "--spacing"},
      {{"--jaw", "maxillary", "--transfer-syntax", "jpeg-lossy", "--out", out}, "jpeg-lossy"},
      {{"--jaw", "incisor", "--out", out}, "--jaw"},
      {{"--out", out}, "--jaw"},
      {{"--jaw", "maxillary"}, "--out"},
      {{"--jaw", "maxillary", "--tilt-x", "abc", "--out", out}, "--tilt-x"},
      {{"--jaw", "maxillary", "--acr-nema", "--transfer-syntax", "rle", "--out", out}, "--acr-nema"},
      {{"--jaw", "maxillary", "--bogus", "--out", out}, "--bogus"},
      // The cast family's options.
      {{"--jaw", "maxillary", "--ridge", "13", "--out", out}, "--ridge"},
      {{"--jaw", "maxillary", "--base", "30", "--out", out}, "--base"},
      {{"--jaw", "maxillary", "--missing", "11,1x", "--out", out}, "--missing"},
      {{"--jaw", "maxillary", "--missing", "19", "--out", out}, "--missing"},
      {{"--jaw", "maxillary", "--needles", "sideways", "--out", out}, "--needles"},
      {{"--jaw", "maxillary", "--needle-lean", "12", "--out", out}, "--needle-lean"},
      {{"--jaw", "maxillary", "--slice-spacing", "0", "--out", out}, "--slice-spacing"},
      {{"--jaw", "maxillary", "--variety", "-3", "--out", out}, "--variety"},
      {{"--jaw", "maxillary", "--tip", "11:5", "--out", out}, "--tip"},
      {{"--jaw", "maxillary", "--tip", "11:5:12", "--out", out}, "--tip"},
      {{"--jaw", "maxillary", "--third-molars", "17", "--out", out}, "--third-molars"},
      {{"--jaw", "maxillary", "--deciduous", "56", "--out", out}, "--deciduous"},
      {{"--jaw", "maxillary", "--base-form", "oval", "--out", out}, "--base-form"},
      {{"--jaw", "maxillary", "--base-form", "trimmed", "--base-edge", "9", "--out", out}, "--base-edge"},
      {{"--jaw", "maxillary", "--metal-streaks", "2000", "--out", out}, "--metal-streaks"},
      {{"--jaw", "maxillary", "--metal-streaks", "300", "--streak-count", "40", "--out", out}, "--streak-count"},
  };
  for (const auto& [args, named] : cases) {
    const auto r = phantom(args);
    EXPECT_EQ(r.exitCode, 2) << named << ": " << r.err;
    EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
  }
}

TEST(PhantomCli, UnwritableOutputExitsOne) {
  testing::TempDir dir;
  std::ofstream(dir / "file") << "x";
  const auto r = phantom({"--jaw", "maxillary", "--slices", "2", "--out", (dir / "file" / "sub").string()});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("file"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace divitor
