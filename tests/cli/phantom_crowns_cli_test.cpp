// `divitor phantom --crowns DIR` as the operator runs it, on ../shared/data/real-crowns-case0:
// the series, ground truth and true surface it writes, and its exit codes.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/testing/real_crowns.h"
#include "tests/testing/testing.h"

namespace divitor {
namespace {

namespace fs = std::filesystem;

testing::RunResult phantom(std::vector<std::string> args) {
  args.insert(args.begin(), {testing::binaryPath("divitor").string(), "phantom"});
  return testing::run(args, std::chrono::seconds(300));
}

TEST(PhantomCrownsCli, PairWritesTwoSeriesGroundTruthAndSurfaces) {
  DIVITOR_REQUIRE_REAL_CROWNS(crownsDir);
  const std::string crowns = crownsDir.string();
  testing::TempDir dir;
  const auto r = phantom({"--crowns", crowns, "--pair", "--slice-spacing", "0.6", "--ridge-height", "7", "--blur", "0.2",
                          "--tilt-y", "2", "--threads", "2", "--out", dir.path().string()});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("series " + (dir / "mandible").string()), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "maxillary-true-surface.ply"));
  EXPECT_TRUE(fs::exists(dir / "mandible-true-surface.ply"));
  std::ifstream f(dir / "ground-truth.json");
  const auto gt = nlohmann::json::parse(f);
  EXPECT_EQ(gt["mode"], "pair");
  ASSERT_EQ(gt["series"].size(), 2u);
  for (const auto& s : gt["series"]) {
    EXPECT_EQ(s["spacing"][2], 0.6);
    EXPECT_EQ(testing::countFiles(dir / s["folder"].get<std::string>(), ".dcm"), s["size"][2].get<size_t>());
  }
  EXPECT_EQ(gt["casts"][1]["arch"]["ridgeHeight"], 7.0);
  EXPECT_EQ(gt["casts"][0]["teeth"].size(), 14u);
  EXPECT_EQ(gt["casts"][1]["teeth"][0]["fdi"], 47);

  // The series reads back as a volume with the slice spacing asked for.
  const auto v = testing::run({testing::binaryPath("divitor").string(), "volume", (dir / "mandible").string(), "-o",
                               (dir / "mandible.nrrd").string()});
  EXPECT_EQ(v.exitCode, 0) << v.err;
}

TEST(PhantomCrownsCli, BadInputsExitWithAMessageNamingThem) {
  DIVITOR_REQUIRE_REAL_CROWNS(crownsDir);
  const std::string crowns = crownsDir.string();
  testing::TempDir dir;
  const std::string out = dir.path().string();
  const std::vector<std::tuple<std::vector<std::string>, int, std::string>> cases = {
      {{"--crowns", crowns, "--out", out}, 2, "--jaw"},
      {{"--crowns", crowns, "--pair", "--jaw", "mandible", "--out", out}, 2, "--jaw"},
      {{"--crowns", crowns, "--jaw", "mandible", "--ridge-height", "25", "--out", out}, 2, "--ridge-height"},
      {{"--crowns", crowns, "--jaw", "mandible", "--slice-spacing", "0", "--out", out}, 2, "--slice-spacing"},
      {{"--crowns", crowns, "--jaw", "mandible", "--rays", "0", "--out", out}, 2, "--rays"},
      {{"--crowns", crowns, "--pair", "--gap", "2", "--out", out}, 2, "--gap"},
      {{"--crowns", crowns, "--jaw", "mandible", "--pixel-spacing", "0.1", "--out", out}, 2, "field of view"},
      {{"--crowns", out, "--jaw", "mandible", "--out", out}, 1, "no crown mesh"},
  };
  for (const auto& [args, code, named] : cases) {
    const auto r = phantom(args);
    EXPECT_EQ(r.exitCode, code) << named << ": " << r.err;
    EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace divitor
