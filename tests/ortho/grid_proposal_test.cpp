// The automatic tooth grid (tooth_grid_proposal.h) on casts with a central incisor missing:
// its space lies wholly on its own side of the midline, so the midline is the gap's end,
// not its middle.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "core/dicom/series.h"
#include "core/ortho/tooth_segmentation.h"
#include "core/phantom/cast_variation.h"
#include "core/phantom/phantom_writer.h"
#include "tests/testing/testing.h"

namespace divitor::ortho {
namespace {

using nlohmann::json;

// Every cell numbered as the true tooth nearest its centre (slice plane), one per present tooth.
void expectNumberedRight(const phantom::PhantomRequest& base, phantom::Jaw jaw) {
  testing::TempDir dir("grid-proposal");
  phantom::PhantomRequest request = base;
  request.surfaceSpacing = 2;  // the true surface is not used here
  request.out = dir.path();
  phantom::writePhantom(request);
  std::ifstream in(dir.path() / "ground-truth.json");
  const json truthFile = json::parse(in);
  const json* cast = nullptr;
  for (const json& c : truthFile["casts"])
    if (c["jaw"] == phantom::jawName(jaw)) cast = &c;
  ASSERT_NE(cast, nullptr);
  std::map<int, std::pair<double, double>> truth;
  for (const json& t : (*cast)["teeth"]) truth[t["fdi"].get<int>()] = {t["centre"][0].get<double>(), t["centre"][1].get<double>()};
  const Volume volume = dicom::loadVolume(dicom::assembleSeries(dicom::collectFiles({dir.path() / phantom::jawName(jaw)})));
  const batch::Arch arch = jaw == phantom::Jaw::Maxillary ? batch::Arch::Maxillary : batch::Arch::Mandible;
  const TeethResult r = segmentTeeth(volume, arch, {});
  ASSERT_EQ(r.grid.size(), 1u);
  EXPECT_EQ(r.grid[0].cells.size(), truth.size());
  for (const batch::ToothCell& cell : r.grid[0].cells) {
    const Vec3 c = volume.toPatient(cell.column + cell.width / 2 - 0.5, cell.row + cell.height / 2 - 0.5, r.grid[0].slice);
    int nearest = 0;
    double best = INFINITY;
    for (const auto& [fdi, p] : truth)
      if (std::hypot(p.first - c.x, p.second - c.y) < best) best = std::hypot(p.first - c.x, p.second - c.y), nearest = fdi;
    EXPECT_EQ(cell.fdi, nearest);
  }
  EXPECT_EQ(r.teeth.size(), truth.size());
}

// The cast family's varieties 16 (21 and 23 missing) and 20 (21 missing): the quadrant
// beside the gap was numbered one tooth off (5 and 6 of 12 teeth right).
TEST(GridProposal, AMissingCentralIncisorsSpaceStaysOnItsSide) {
  for (uint64_t seed : {16, 20}) {
    SCOPED_TRACE("variety " + std::to_string(seed));
    const phantom::Variety v = phantom::drawVariety(seed);
    ASSERT_TRUE(v.cast.missing.count(21));
    phantom::PhantomRequest request;
    request.exam = phantom::varietyExam(v);  // as bench/robustness scans it
    request.noiseSigma = v.scan.noiseHu;
    expectNumberedRight(request, phantom::Jaw::Maxillary);
  }
}

}  // namespace
}  // namespace divitor::ortho
