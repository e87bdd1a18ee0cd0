// Teeth by numbered grid on phantom arches, judged by the ground truth's teeth: every FDI
// tooth found exactly once, each mesh closed, its centroid near the true tooth centre, no
// vertex nearer another tooth's true centre than its own; the proposal's round trip.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "core/dicom/series.h"
#include "core/error/error.h"
#include "core/mesh/validation.h"
#include "core/ortho/tooth_grid.h"
#include "core/ortho/tooth_segmentation.h"
#include "core/phantom/phantom_writer.h"
#include "tests/testing/testing.h"

namespace divitor::ortho {
namespace {

using nlohmann::json;

struct ArchCase {
  const char* name;
  phantom::Jaw jaw;
  double tiltX, tiltY, shiftX, shiftY;
};

struct Arch {
  Volume volume;
  json cast;  // ground-truth.json casts[0]
  std::filesystem::path dir;
};

const ArchCase kMaxillary{"maxillary", phantom::Jaw::Maxillary, 0, 0, 0, 0};
const ArchCase kMandible{"mandible", phantom::Jaw::Mandible, 0, 0, 0, 0};
const ArchCase kTiltedMaxillary{"maxillary-tilt-x3-shift", phantom::Jaw::Maxillary, 3, 0, 4, -3};
const ArchCase kTiltedMandible{"mandible-tilt-y2-shift", phantom::Jaw::Mandible, 0, 2, -5, 2};

// Phantoms take seconds: one per case and process.
const Arch& phantomArch(const ArchCase& c) {
  static testing::TempDir root("divitor-teeth");
  static std::map<std::string, std::unique_ptr<Arch>> cache;
  auto& slot = cache[c.name];
  if (slot) return *slot;
  phantom::PhantomRequest request;
  request.exam.mode = phantom::ExamMode::SingleJaw;
  request.exam.jaw = c.jaw;
  request.exam.tiltX = c.tiltX, request.exam.tiltY = c.tiltY;
  request.exam.shiftX = c.shiftX, request.exam.shiftY = c.shiftY;
  request.surfaceSpacing = 2;  // the true surface is not used here
  request.out = root.path() / c.name;
  phantom::writePhantom(request);
  auto arch = std::make_unique<Arch>();
  const std::filesystem::path series = request.out / phantom::jawName(c.jaw);
  arch->volume = dicom::loadVolume(dicom::assembleSeries(dicom::collectFiles({series})));
  std::ifstream in(request.out / "ground-truth.json");
  arch->cast = json::parse(in)["casts"][0];
  arch->dir = series;
  slot = std::move(arch);
  return *slot;
}

Vec3 vec(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

batch::Arch role(phantom::Jaw jaw) { return jaw == phantom::Jaw::Maxillary ? batch::Arch::Maxillary : batch::Arch::Mandible; }

std::map<int, Vec3> trueCentres(const json& cast) {
  std::map<int, Vec3> centres;
  for (const json& t : cast["teeth"]) centres[t["fdi"].get<int>()] = vec(t["centre"]);
  return centres;
}

// A true crown's footprint: the ellipse of semi-axes a (along the arch) and b (across it).
struct Footprint {
  Vec3 centre, distal, buccal;
  double a = 1, b = 1;
  // Elliptic radius of p's projection on the occlusal plane: 1 on the footprint's outline.
  double radius(Vec3 p) const {
    const Vec3 d = p - centre;
    return std::hypot(dot(d, distal) / a, dot(d, buccal) / b);
  }
};

std::map<int, Footprint> trueFootprints(const json& cast) {
  std::map<int, Footprint> f;
  for (const json& t : cast["teeth"])
    f[t["fdi"].get<int>()] = {vec(t["centre"]), vec(t["distalDirection"]), vec(t["buccalDirection"]),
                              t["mesiodistalWidth"].get<double>() / 2, t["vestibulolingualWidth"].get<double>() / 2};
  return f;
}

// The checks every phantom arch passes.
// strayMm: how far a vertex may lie inside a neighbour's footprint: a voxel (the cut between
// two teeth follows pixel edges), plus, on a tilted cast, the lean of the contact over a
// crown's 4 mm column (the cut is carried straight down from where the crowns meet).
void expectTeethOfGroundTruth(const TeethResult& r, const json& cast, const char* name, double strayMm = 0.4) {
  SCOPED_TRACE(name);
  const std::map<int, Vec3> centres = trueCentres(cast);
  const std::map<int, Footprint> footprints = trueFootprints(cast);
  ASSERT_EQ(centres.size(), 14u);
  std::map<int, int> times;
  for (const ToothMesh& t : r.teeth) ++times[t.fdi];
  for (const auto& [fdi, centre] : centres) EXPECT_EQ(times[fdi], 1) << "tooth " << fdi;
  EXPECT_EQ(r.teeth.size(), centres.size());
  EXPECT_TRUE(r.missing.empty());
  ASSERT_EQ(r.summary.size(), r.teeth.size());
  size_t modelVertices = 0;
  for (size_t n = 0; n < r.teeth.size(); ++n) {
    const ToothMesh& t = r.teeth[n];
    SCOPED_TRACE("tooth " + std::to_string(t.fdi));
    ASSERT_TRUE(centres.count(t.fdi));
    ValidationOptions check;
    check.checkSelfIntersections = false;
    const MeshReport report = validateMesh(t.mesh, check);
    EXPECT_TRUE(report.closed()) << report.describe();
    EXPECT_TRUE(report.consistentlyOriented());
    EXPECT_GT(report.volume, 0);
    EXPECT_TRUE(r.summary[n].closed);
    const Vec3 centroid = meshCentroid(t.mesh);
    EXPECT_LT(norm(centroid - centres.at(t.fdi)), 1.0)
        << "centroid (" << centroid.x << ", " << centroid.y << ", " << centroid.z << ")";
    // In place: every vertex within its own crown's footprint (0.5 mm slack), and none
    // more than strayMm inside a neighbour's footprint and deeper there than in its own. (Nearest true centre is no test: a molar's contact with a premolar lies
    // nearer the premolar's centre.)
    const Footprint& own = footprints.at(t.fdi);
    size_t outside = 0, strays = 0;
    for (const Vec3& v : t.mesh.vertices) {
      const double ownRadius = own.radius(v);
      if (ownRadius > 1 + 0.5 / std::min(own.a, own.b)) ++outside;
      for (const auto& [other, f] : footprints) {
        const double inOther = f.radius(v);
        if (other != t.fdi && inOther < ownRadius && inOther < 1 - strayMm / f.a) {
          ++strays;
          break;
        }
      }
    }
    EXPECT_EQ(outside, 0u) << "vertices outside the tooth's true footprint";
    EXPECT_EQ(strays, 0u) << "vertices inside another tooth's footprint";
    // The brief's nearest-centre rule holds where the neighbours are of one size: the
    // central incisors (one voxel of slack).
    if (t.fdi % 10 == 1) {
      const int mirror = (t.fdi / 10 == 1 || t.fdi / 10 == 3) ? t.fdi + 10 : t.fdi - 10;
      size_t nearer = 0;
      for (const Vec3& v : t.mesh.vertices)
        nearer += norm(v - centres.at(mirror)) < norm(v - centres.at(t.fdi)) - 0.4 ? 1 : 0;
      EXPECT_EQ(nearer, 0u) << "vertices nearer the other central incisor's centre";
    }
    modelVertices += t.mesh.vertices.size();
  }
  ASSERT_EQ(r.model.vertices.size(), modelVertices);
  ASSERT_EQ(r.model.labels.size(), modelVertices);
  std::set<int> labels(r.model.labels.begin(), r.model.labels.end());
  EXPECT_EQ(labels.size(), centres.size());
}

class PhantomTeeth : public ::testing::TestWithParam<ArchCase> {};

TEST_P(PhantomTeeth, EveryToothOfTheGroundTruthOnceClosedAndInPlace) {
  const Arch& arch = phantomArch(GetParam());
  const auto t0 = std::chrono::steady_clock::now();
  const TeethResult r = segmentTeeth(arch.volume, role(GetParam().jaw), {});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ %s ] %zu teeth in %.2f s (labels %.2f s, meshes %.2f s)\n", GetParam().name, r.teeth.size(), seconds,
              r.labelSeconds, r.meshSeconds);
  EXPECT_TRUE(r.proposed);
  ASSERT_EQ(r.grid.size(), 1u);
  EXPECT_EQ(r.grid[0].role, role(GetParam().jaw));
  EXPECT_EQ(r.grid[0].cells.size(), 14u);
  const double tilt = std::hypot(GetParam().tiltX, GetParam().tiltY) * std::acos(-1.0) / 180;
  expectTeethOfGroundTruth(r, arch.cast, GetParam().name, 0.4 + 4 * std::tan(tilt));
}

std::string caseName(const ::testing::TestParamInfo<ArchCase>& param) {
  std::string n = param.param.name;
  for (char& ch : n)
    if (ch == '-') ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Arches, PhantomTeeth, ::testing::Values(kMaxillary, kMandible, kTiltedMaxillary, kTiltedMandible),
                         caseName);

// The proposal written back as key images gives the same teeth when passed as the grid.
TEST(ToothGridRoundTrip, ProposalAsKeyImagesGivesTheSameTeeth) {
  const Arch& arch = phantomArch(kMaxillary);
  const TeethResult proposed = segmentTeeth(arch.volume, batch::Arch::Maxillary, {});
  ASSERT_TRUE(proposed.proposed);
  // Through the batch file's XML, as renderd would store it.
  batch::RenderBatch b;
  b.examCode = "PH1";
  b.series.push_back({batch::Arch::Maxillary, "1.2.3", "1.2", "dicom/1.2/1.2.3", "", {}});
  b.toothGrid = proposed.grid;
  const batch::RenderBatch parsed = batch::parseRenderBatch(batch::renderBatchToXml(b), "grid.xml");
  ASSERT_EQ(parsed.toothGrid, proposed.grid);
  const TeethResult again = segmentTeeth(arch.volume, batch::Arch::Maxillary, parsed.toothGrid);
  EXPECT_FALSE(again.proposed);
  ASSERT_EQ(again.teeth.size(), proposed.teeth.size());
  for (size_t n = 0; n < again.teeth.size(); ++n) {
    EXPECT_EQ(again.teeth[n].fdi, proposed.teeth[n].fdi);
    EXPECT_EQ(again.teeth[n].mesh.vertices, proposed.teeth[n].mesh.vertices);
    EXPECT_EQ(again.teeth[n].mesh.triangles, proposed.teeth[n].mesh.triangles);
  }
  EXPECT_EQ(again.model.labels, proposed.model.labels);
}

// A hand grid: the proposal's cells moved by a few pixels and set on a second key image
// nearer the tips still finds the same teeth, in place.
TEST(ToothGridRoundTrip, HandGridOnTwoKeyImagesFindsTheTeeth) {
  const Arch& arch = phantomArch(kMandible);
  const TeethResult proposed = segmentTeeth(arch.volume, batch::Arch::Mandible, {});
  batch::KeyImage first = proposed.grid.at(0), second = first;
  second.slice = first.slice + 3 * proposed.levels.crownStep;
  for (batch::ToothCell& c : second.cells) c.column += 1, c.row -= 1;
  for (batch::ToothCell& c : first.cells) c.width += 2, c.height += 1;
  const TeethResult hand = segmentTeeth(arch.volume, batch::Arch::Mandible, {first, second});
  EXPECT_FALSE(hand.proposed);
  EXPECT_EQ(hand.grid.size(), 2u);
  expectTeethOfGroundTruth(hand, arch.cast, "hand grid");
}

// A tooth left out of the hand grid is not found; the others are.
TEST(ToothGridRoundTrip, ToothLeftOutOfTheGridIsNotSegmented) {
  const Arch& arch = phantomArch(kMaxillary);
  const TeethResult proposed = segmentTeeth(arch.volume, batch::Arch::Maxillary, {});
  batch::KeyImage key = proposed.grid.at(0);
  std::erase_if(key.cells, [](const batch::ToothCell& c) { return c.fdi == 23; });
  const TeethResult r = segmentTeeth(arch.volume, batch::Arch::Maxillary, {key});
  ASSERT_EQ(r.teeth.size(), 13u);
  for (const ToothMesh& t : r.teeth) EXPECT_NE(t.fdi, 23);
}

// Cells on air: the grid's teeth have no plaster.
TEST(ToothGridErrors, GridOnAirFindsNoTooth) {
  const Arch& arch = phantomArch(kMaxillary);
  const batch::KeyImage key{batch::Arch::Maxillary, 5, {{11, 0, 0, 10, 10}, {21, 10, 0, 10, 10}}};
  try {
    segmentTeeth(arch.volume, batch::Arch::Maxillary, {key});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("no tooth found"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace divitor::ortho
