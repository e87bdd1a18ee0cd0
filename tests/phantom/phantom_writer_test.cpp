// The written exam: files, ground truth and headers agree, bytes are deterministic, and
// the series assemble back (through DIVITOR's reader) into exactly the voxelised volume.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "core/dicom/instance_file.h"
#include "core/dicom/series.h"
#include "core/error/error.h"
#include "core/phantom/phantom_writer.h"
#include "core/phantom/true_surface.h"
#include "tests/testing/testing.h"

namespace divitor::phantom {
namespace {

nlohmann::json readJson(const std::filesystem::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

std::string bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(PhantomWriter, SameSeedWritesTheSameBytes) {
  testing::TempDir a, b;
  PhantomRequest r;
  r.exam.jaw = Jaw::Mandible;
  r.exam.slices = 6;
  r.exam.seed = 5;
  r.syntax = dicom::WriteSyntax::JpegLs;
  r.out = a.path();
  const PhantomReport report = writePhantom(r);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("short-stack"), std::string::npos);
  r.out = b.path();
  writePhantom(r);
  size_t compared = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(a.path())) {
    if (!e.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(e.path(), a.path());
    const std::string x = bytes(e.path()), y = bytes(b.path() / rel);
    const auto at = std::mismatch(x.begin(), x.end(), y.begin(), y.end());
    EXPECT_TRUE(x == y) << rel << " differs between two runs at byte " << (at.first - x.begin()) << " of " << x.size();
    ++compared;
  }
  EXPECT_EQ(compared, 6u + 2u);  // slices, ground-truth.json, true-surface.ply
}

TEST(PhantomWriter, PairOfOneStudyReadsBackAsTheVoxelisedVolumes) {
  testing::TempDir dir;
  PhantomRequest r;
  r.exam.mode = ExamMode::Pair;
  r.exam.tiltX = 1;
  r.exam.seed = 9;
  r.syntax = dicom::WriteSyntax::Jpeg2000;
  r.out = dir.path();
  const PhantomReport report = writePhantom(r);
  EXPECT_TRUE(report.warnings.empty());
  ASSERT_EQ(report.seriesFolders.size(), 2u);

  const auto gt = readJson(dir / "ground-truth.json");
  EXPECT_EQ(gt["mode"], "pair");
  ASSERT_EQ(gt["series"].size(), 2u);
  ASSERT_EQ(gt["casts"].size(), 2u);
  EXPECT_EQ(gt["casts"][0]["teeth"].size(), 14u);
  EXPECT_EQ(gt["casts"][1]["teeth"][0]["fdi"], 41);
  EXPECT_TRUE(gt.contains("occlusion"));
  const double bolton = gt["occlusion"]["boltonOverallPercent"];
  EXPECT_NEAR(bolton, 91.4, 1.5);

  const ExamLayout layout = layoutExam(r.exam);
  VoxeliseOptions vox;
  vox.seed = 9;
  for (size_t s = 0; s < 2; ++s) {
    const SeriesPlan& plan = layout.series[s];
    const auto files = dicom::collectFiles({dir / plan.folder});
    ASSERT_EQ(files.size(), static_cast<size_t>(plan.grid.size[2]));
    const dicom::AssembledSeries series = dicom::assembleSeries(files);
    ASSERT_TRUE(series.ok()) << series.errorSummary();
    const dicom::GenericHeader& h = series.header;
    EXPECT_EQ(h.study.instanceUid, gt["studyInstanceUid"].get<std::string>());
    EXPECT_EQ(h.series.instanceUid, gt["series"][s]["seriesInstanceUid"].get<std::string>());
    EXPECT_EQ(h.study.accessionNumber, gt["accessionNumber"].get<std::string>());
    EXPECT_EQ(h.patient.id, gt["patientId"].get<std::string>());
    EXPECT_EQ(h.series.description, s == 0 ? "Maxillary" : "Mandible");
    EXPECT_EQ(h.equipment.manufacturer, "DIVITOR phantom");
    EXPECT_EQ(h.instances[0].transferSyntaxUid, "1.2.840.10008.1.2.4.90");
    const Volume v = dicom::loadVolume(series);
    EXPECT_EQ(v.size, plan.grid.size);
    EXPECT_NEAR(v.origin.z, plan.grid.origin.z, 1e-6);
    EXPECT_NEAR(v.spacing.z, plan.grid.spacing, 1e-6);
    vox.noiseLabel = plan.folder;
    const Volume expected = voxelise(plan.grid, layout.casts, vox);
    EXPECT_TRUE(v.hu == expected.hu) << plan.folder << ": written pixels differ from the voxelised volume";

    const std::string ply = gt["casts"][s]["trueSurface"];
    EXPECT_EQ(readSurfacePly(dir / ply).size(), gt["casts"][s]["trueSurfacePoints"].get<size_t>());
  }
}

TEST(PhantomWriter, AcrNemaSeriesAssemblesFromTheRetiredGeometryTags) {
  testing::TempDir dir;
  PhantomRequest r;
  r.exam.mode = ExamMode::SingleSeries;
  r.exam.slices = 4;
  r.acrNema = true;
  r.out = dir.path();
  writePhantom(r);
  const auto gt = readJson(dir / "ground-truth.json");
  EXPECT_EQ(gt["series"][0]["description"], "Both jaws");
  EXPECT_EQ(gt["series"][0]["encoding"], "acr-nema");
  const dicom::InstanceFile f = dicom::InstanceFile::open(dir / "both" / "CT0001.dcm");
  EXPECT_EQ(f.header().instances[0].positionSource, dicom::GeometrySource::RetiredAcrNema);
  EXPECT_EQ(f.header().series.description, "Both jaws");
}

TEST(PhantomWriter, BadRequestsAreUsageErrorsAndWriteNothing) {
  testing::TempDir dir;
  PhantomRequest r;
  r.out = dir / "x";
  r.exam.size = 300;
  try {
    writePhantom(r);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
    EXPECT_NE(std::string(e.what()).find("--size"), std::string::npos);
  }
  r.exam.size = 256;
  r.surfaceSpacing = 0;
  EXPECT_THROW(writePhantom(r), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "x"));
}

}  // namespace
}  // namespace divitor::phantom
