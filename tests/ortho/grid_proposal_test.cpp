// The automatic tooth grid (tooth_grid_proposal.h) on phantom arches with a central incisor
// missing: its space lies wholly on its own side of the midline, so the midline is the
// gap's end, not its middle (a quadrant was renumbered one tooth off: varieties 16 and 20
// of the cast family).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "core/dicom/series.h"
#include "core/ortho/tooth_segmentation.h"
#include "core/phantom/phantom_writer.h"
#include "tests/testing/testing.h"

namespace divitor::ortho {
namespace {

using nlohmann::json;

// Every cell numbered as the true tooth nearest its centre (slice plane), one per present tooth.
void expectNumberedRight(phantom::Jaw jaw, std::set<int> missing, double tiltX) {
  testing::TempDir dir("grid-proposal");
  phantom::PhantomRequest request;
  request.exam.jaw = jaw;
  request.exam.variation.missing = missing;
  request.exam.tiltX = tiltX;
  request.surfaceSpacing = 2;  // the true surface is not used here
  request.out = dir.path();
  phantom::writePhantom(request);
  std::ifstream in(dir.path() / "ground-truth.json");
  const json cast = json::parse(in)["casts"][0];
  std::map<int, std::pair<double, double>> truth;
  for (const json& t : cast["teeth"]) truth[t["fdi"].get<int>()] = {t["centre"][0].get<double>(), t["centre"][1].get<double>()};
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

TEST(GridProposal, AMissingCentralIncisorsSpaceStaysOnItsSide) {
  expectNumberedRight(phantom::Jaw::Maxillary, {21}, 0);
  expectNumberedRight(phantom::Jaw::Maxillary, {11, 23}, 2);
  expectNumberedRight(phantom::Jaw::Mandible, {41}, -2);
}

}  // namespace
}  // namespace divitor::ortho
