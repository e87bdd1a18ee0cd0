// `divitor teeth` end to end on a phantom series: the teeth it prints, the files it writes
// (per-tooth STL, labelled PLY, the grid as a render batch file), the grid passed back,
// and its errors (exit 1 for a bad grid, 2 for bad usage).
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>
#include <string>

#include "core/batch/render_batch.h"
#include "core/mesh/ply.h"
#include "core/mesh/stl.h"
#include "core/mesh/validation.h"
#include "tests/testing/testing.h"

namespace divitor {
namespace {

namespace fs = std::filesystem;
using testing::binaryPath;
using testing::run;

const fs::path& phantomDir() {
  static testing::TempDir root("divitor-teeth-cli");
  static bool made = false;
  if (!made) {
    const auto r = run({binaryPath("divitor").string(), "phantom", "--jaw", "mandible", "--surface-spacing", "2", "--out",
                        (root.path() / "ph").string()});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    made = true;
  }
  static const fs::path dir = root.path() / "ph";
  return dir;
}

// The FDI numbers of the "fdi triangles voxels closed" table lines.
std::set<int> printedTeeth(const std::string& out, bool closedOnly) {
  std::set<int> teeth;
  const std::regex line(R"(^(\d\d)\s+(\d+)\s+(\d+)\s+(yes|NO)\s)");
  std::smatch m;
  size_t at = 0;
  while (at < out.size()) {
    const size_t end = out.find('\n', at);
    const std::string l = out.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (std::regex_search(l, m, line) && (!closedOnly || m[4] == "yes")) teeth.insert(std::stoi(m[1]));
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return teeth;
}

const std::set<int> kMandibleTeeth{31, 32, 33, 34, 35, 36, 37, 41, 42, 43, 44, 45, 46, 47};

TEST(TeethCli, ProposesTheGridAndWritesEveryTooth) {
  testing::TempDir out("divitor-teeth-out");
  const auto r = run({binaryPath("divitor").string(), "teeth", (phantomDir() / "mandible").string(), "-o",
                      out.path().string()});
  ASSERT_EQ(r.exitCode, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("arch: mandible"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(proposed)"), std::string::npos) << r.out;
  EXPECT_EQ(printedTeeth(r.out, true), kMandibleTeeth) << r.out;
  EXPECT_NE(r.out.find("teeth: 14 found, 0 missing"), std::string::npos) << r.out;
  for (int fdi : kMandibleTeeth) {
    const fs::path stl = out / ("tooth-" + std::to_string(fdi) + ".stl");
    ASSERT_TRUE(fs::exists(stl)) << stl;
    ValidationOptions check;
    check.checkSelfIntersections = false;
    EXPECT_TRUE(validateMesh(readStl(stl), check).closed()) << stl;
  }
  const PlyContent ply = readPly(out / "teeth.ply");
  ASSERT_TRUE(ply.mesh.hasLabels());
  EXPECT_EQ(std::set<int>(ply.mesh.labels.begin(), ply.mesh.labels.end()), kMandibleTeeth);
  const batch::RenderBatch grid = batch::readRenderBatchFile(out / "tooth-grid.render.xml");
  ASSERT_EQ(grid.toothGrid.size(), 1u);
  EXPECT_EQ(grid.toothGrid[0].role, batch::Arch::Mandible);
  EXPECT_EQ(grid.toothGrid[0].cells.size(), 14u);
  ASSERT_EQ(grid.series.size(), 1u);
  EXPECT_EQ(grid.series[0].role, batch::Arch::Mandible);

  // The grid written back is the grid used: the same teeth, not proposed.
  testing::TempDir again("divitor-teeth-again");
  const auto r2 = run({binaryPath("divitor").string(), "teeth", (phantomDir() / "mandible").string(), "-o",
                       again.path().string(), "--grid", (out / "tooth-grid.render.xml").string()});
  ASSERT_EQ(r2.exitCode, 0) << r2.out << r2.err;
  EXPECT_EQ(r2.out.find("(proposed)"), std::string::npos) << r2.out;
  EXPECT_EQ(printedTeeth(r2.out, true), kMandibleTeeth) << r2.out;
  EXPECT_EQ(testing::readFile(again / "teeth.ply"), testing::readFile(out / "teeth.ply"));
}

TEST(TeethCli, BadGridFileIsExitOneNamingTheCell) {
  testing::TempDir out("divitor-teeth-bad");
  const fs::path grid = out / "grid.render.xml";
  testing::writeFile(grid,
                     "<render-batch version=\"1\">\n"
                     "  <exam code=\"PH1\"/>\n"
                     "  <series role=\"mandible\" series-uid=\"1.2.3\" study-uid=\"1.2\" directory=\"x\"/>\n"
                     "  <tooth-grid>\n"
                     "    <key-image role=\"mandible\" slice=\"9999\">\n"
                     "      <cell fdi=\"31\" column=\"10\" row=\"10\" width=\"5\" height=\"5\"/>\n"
                     "    </key-image>\n"
                     "  </tooth-grid>\n"
                     "</render-batch>\n");
  const auto r = run({binaryPath("divitor").string(), "teeth", (phantomDir() / "mandible").string(), "-o",
                      (out / "o").string(), "--grid", grid.string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("<tooth-grid><key-image role=mandible slice=9999>: slice out of range"), std::string::npos)
      << r.err;

  testing::writeFile(grid, "<render-batch version=\"1\"><exam code=\"PH1\"/><tooth-grid>");
  const auto truncated = run({binaryPath("divitor").string(), "teeth", (phantomDir() / "mandible").string(), "-o",
                              (out / "o").string(), "--grid", grid.string()});
  EXPECT_EQ(truncated.exitCode, 1);
  EXPECT_NE(truncated.err.find(grid.string()), std::string::npos) << truncated.err;
}

TEST(TeethCli, UsageErrorsAreExitTwo) {
  const auto noOut = run({binaryPath("divitor").string(), "teeth", (phantomDir() / "mandible").string()});
  EXPECT_EQ(noOut.exitCode, 2);
  EXPECT_NE(noOut.err.find("out"), std::string::npos) << noOut.err;
  const auto badJaw = run({binaryPath("divitor").string(), "teeth", (phantomDir() / "mandible").string(), "-o", "/tmp/x",
                           "--jaw", "both"});
  EXPECT_EQ(badJaw.exitCode, 2);
  EXPECT_NE(badJaw.err.find("--jaw"), std::string::npos) << badJaw.err;
  const auto help = run({binaryPath("divitor").string(), "teeth", "--help"});
  EXPECT_EQ(help.exitCode, 0);
  EXPECT_NE(help.out.find("usage: divitor teeth"), std::string::npos);
}

}  // namespace
}  // namespace divitor
