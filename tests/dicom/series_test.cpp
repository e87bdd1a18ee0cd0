// Series assembly from real files: the shared/data series (uniform, InstanceNumber all 1,
// gantry tilt with irregular spacing, multi-frame), folders holding several series, and
// broken series made from copies (missing slice, duplicates, unreadable file).
#include "core/dicom/series.h"

#include <gtest/gtest.h>

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/oflog/oflog.h>

#include <cmath>
#include <numbers>
#include <set>

#include "core/dicom/instance_file.h"
#include "core/error/error.h"
#include "core/image/nrrd.h"
#include "tests/testing/testing.h"

namespace divitor::dicom {
namespace {

namespace fs = std::filesystem;

const SeriesIssue* findIssue(const AssembledSeries& s, const std::string& code) {
  for (const auto& i : s.issues)
    if (i.code == code) return &i;
  return nullptr;
}

std::string codes(const AssembledSeries& s) {
  std::string out;
  for (const auto& i : s.issues) out += (i.severity == Severity::Error ? "E:" : "W:") + i.code + " ";
  return out;
}

void expectIssue(const AssembledSeries& s, const std::string& code, Severity severity) {
  const SeriesIssue* i = findIssue(s, code);
  ASSERT_NE(i, nullptr) << "expected " << code << ", got " << codes(s);
  EXPECT_EQ(i->severity, severity) << i->message;
}

AssembledSeries assembleDir(const fs::path& dir, AssembleOptions options = {}) {
  return assembleSeries(collectFiles({dir}), options);
}

std::vector<int16_t> decodeFile(const fs::path& file, size_t frame = 0) {
  const InstanceFile f = InstanceFile::open(file);
  const auto& p = f.header().instances.at(frame).pixel;
  std::vector<int16_t> hu(static_cast<size_t>(p.rows) * static_cast<size_t>(p.columns));
  f.decodeHu(frame, hu);
  return hu;
}

std::vector<int16_t> sliceOf(const Volume& v, int k) { return {v.slice(k), v.slice(k) + v.sliceVoxels()}; }

// A copy of the Philips series in a temp folder, without some files.
void copySeries(const fs::path& from, const fs::path& to, const std::set<std::string>& leaveOut = {}) {
  for (const auto& e : fs::directory_iterator(from))
    if (!leaveOut.count(e.path().filename().string())) fs::copy_file(e.path(), to / e.path().filename());
}

// Rewrites a copy of a DICOM file with DCMTK: a new SOP instance, optionally other pixels.
void writeVariant(const fs::path& from, const fs::path& to, bool changePixels) {
  OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
  DcmFileFormat file;
  ASSERT_TRUE(file.loadFile(from.c_str()).good());
  DcmDataset* ds = file.getDataset();
  char uid[100];
  ASSERT_TRUE(ds->putAndInsertString(DCM_SOPInstanceUID, dcmGenerateUniqueIdentifier(uid, SITE_INSTANCE_UID_ROOT)).good());
  file.getMetaInfo()->putAndInsertString(DCM_MediaStorageSOPInstanceUID, uid);
  if (changePixels) {
    const Uint16* pixels = nullptr;
    unsigned long count = 0;
    ASSERT_TRUE(ds->findAndGetUint16Array(DCM_PixelData, pixels, &count).good());
    std::vector<Uint16> changed(pixels, pixels + count);
    for (size_t i = 0; i < changed.size(); i += 7) changed[i] = static_cast<Uint16>(changed[i] + 100);
    ASSERT_TRUE(ds->putAndInsertUint16Array(DCM_PixelData, changed.data(), count).good());
  }
  ASSERT_TRUE(file.saveFile(to.c_str(), EXS_LittleEndianExplicit).good());
}

fs::path philips(const fs::path& data) { return data / "ct-philips-head-phantom-5mm/series-2010-std-brain-5mm"; }

TEST(Series, PhilipsFiveMillimetreSeriesIsUniform) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const auto s = assembleDir(philips(data));
  ASSERT_TRUE(s.ok()) << s.errorSummary();
  EXPECT_TRUE(s.issues.empty()) << codes(s);
  const auto& g = s.header.geometry;
  EXPECT_TRUE(g.valid);
  EXPECT_EQ(g.size, (std::array<int, 3>{512, 512, 28}));
  EXPECT_DOUBLE_EQ(g.spacing.x, 0.451171875);
  EXPECT_DOUBLE_EQ(g.spacing.y, 0.451171875);
  EXPECT_NEAR(g.spacing.z, 5.0, 1e-6);
  EXPECT_NEAR(g.origin.x, -115.5, 1e-9);
  EXPECT_NEAR(g.origin.y, -1.85, 1e-9);
  EXPECT_NEAR(g.origin.z, 696.21, 1e-6);
  ASSERT_EQ(s.header.instances.size(), 28u);
  // Names I10, I100, I110 ... do not sort by name: the order must come from positions.
  EXPECT_EQ(s.header.instances.front().fileName, "I10");
  EXPECT_EQ(s.header.instances[9].fileName, "I100");
  EXPECT_EQ(s.header.instances.back().fileName, "I280");
  for (size_t n = 0; n + 1 < 28; ++n) EXPECT_LT(s.header.instances[n].position->z, s.header.instances[n + 1].position->z);
  EXPECT_EQ(s.header.series.description, "STD BRAIN 5MM");
}

TEST(Series, LoadVolumePutsEachDecodedSliceInItsPlace) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const auto s = assembleDir(philips(data));
  ASSERT_TRUE(s.ok()) << s.errorSummary();
  const Volume v = loadVolume(s);
  EXPECT_EQ(v.size, (std::array<int, 3>{512, 512, 28}));
  EXPECT_EQ(v.hu.size(), v.voxelCount());
  for (int k : {0, 5, 27}) EXPECT_EQ(sliceOf(v, k), decodeFile(s.slices[static_cast<size_t>(k)].file)) << k;
  EXPECT_EQ(s.slices[5].file.filename(), "I60");
  EXPECT_LT(v.at(0, 0, 0), -900);  // air in the corner
  EXPECT_EQ(loadVolume(s, 1).hu, v.hu);
  // toPatient agrees with each slice's ImagePositionPatient.
  for (size_t n = 0; n < s.slices.size(); ++n) {
    const Vec3 p = v.toPatient(0, 0, s.slices[n].slice), q = *s.header.instances[n].position;
    EXPECT_NEAR(norm(p - q), 0, 1e-6) << n;
  }
}

TEST(Series, FolderWithLocalizerIsMixedSeriesUntilOneIsChosen) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const fs::path folder = data / "ct-philips-head-phantom-5mm";
  const auto mixed = assembleDir(folder);
  EXPECT_FALSE(mixed.ok());
  expectIssue(mixed, "mixed-series", Severity::Error);
  expectIssue(mixed, "not-dicom", Severity::Warning);  // README.md and the license text
  EXPECT_NE(findIssue(mixed, "mixed-series")->message.find("STD BRAIN 5MM"), std::string::npos);
  EXPECT_THROW(loadVolume(mixed), Error);

  AssembleOptions options;
  options.seriesInstanceUid = assembleDir(philips(data)).header.series.instanceUid;
  const auto chosen = assembleDir(folder, options);
  ASSERT_TRUE(chosen.ok()) << chosen.errorSummary();
  EXPECT_EQ(chosen.header.geometry.size[2], 28);

  options.seriesInstanceUid = "1.2.3.4.404";
  expectIssue(assembleDir(folder, options), "series-not-found", Severity::Error);
}

TEST(Series, JawSubsetIsSortedByPositionsNotInstanceNumber) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const auto s = assembleDir(data / "ct-headneck-jaw-subset/series");
  ASSERT_TRUE(s.ok()) << s.errorSummary();
  expectIssue(s, "mixed-pixel-encoding", Severity::Warning);  // BitsStored 12 and 13 in one series
  EXPECT_EQ(s.header.geometry.size, (std::array<int, 3>{511, 511, 30}));
  EXPECT_NEAR(s.header.geometry.spacing.z, 3.0, 1e-6);
  EXPECT_NEAR(s.header.geometry.origin.z, -171, 1e-6);
  EXPECT_EQ(s.header.instances.front().fileName, "IMG_00057.dcm");  // z = -3·N: the last file is the lowest
  EXPECT_EQ(s.header.instances.back().fileName, "IMG_00028.dcm");
  const Volume v = loadVolume(s);
  EXPECT_EQ(sliceOf(v, 29), decodeFile(s.slices[29].file));
}

TEST(Series, GantryTiltSeriesWithTwoSpacingsIsRefusedButEachSubStackAssembles) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const fs::path dir = data / "ct-ge-head-gantry-tilt/series-2";
  const auto whole = assembleDir(dir);
  // 4 mm steps, one of 1.08 mm, then 7 mm steps: no uniform grid, and 7 is no multiple
  // of 4, so neither a spacing nor missing slices describe it. Refused, not resampled.
  EXPECT_FALSE(whole.ok());
  expectIssue(whole, "uneven-spacing", Severity::Error);
  expectIssue(whole, "gantry-tilt", Severity::Warning);
  expectIssue(whole, "mixed-slice-thickness", Severity::Warning);
  EXPECT_EQ(findIssue(whole, "missing-slices"), nullptr);
  const std::string& m = findIssue(whole, "uneven-spacing")->message;
  EXPECT_NE(m.find("1.081"), std::string::npos) << m;
  EXPECT_NE(m.find("14.dcm and 15.dcm"), std::string::npos) << m;
  try {
    loadVolume(whole);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("uneven-spacing"), std::string::npos);
  }

  std::vector<fs::path> thin, thick;
  for (int i = 1; i <= 28; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%02d.dcm", i);
    (i <= 14 ? thin : thick).push_back(dir / name);
  }
  for (const auto& [files, step] : {std::pair{thin, 4.0}, std::pair{thick, 7.0}}) {
    const auto s = assembleSeries(files);
    ASSERT_TRUE(s.ok()) << s.errorSummary();
    expectIssue(s, "gantry-tilt", Severity::Warning);
    const auto& g = s.header.geometry;
    ASSERT_TRUE(g.gantryTilt.has_value());
    EXPECT_NEAR(*g.gantryTilt, 18.5, 0.05);
    EXPECT_NEAR(g.axes[2].z, 1.0, 1e-6);  // k follows the positions (z only), not the normal
    EXPECT_NEAR(g.spacing.z, step / std::cos(18.5 * std::numbers::pi / 180), 0.02);
    const Volume v = loadVolume(s);
    for (size_t n = 0; n < s.slices.size(); ++n)
      EXPECT_NEAR(norm(v.toPatient(0, 0, s.slices[n].slice) - *s.header.instances[n].position), 0, 0.02) << n;
  }
}

TEST(Series, EnhancedMultiFrameFileGivesOneSlicePerFrame) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const fs::path file = data / "ct-enhanced-multiframe/CT0012.explicit_little_endian.dcm";
  const auto s = assembleSeries({file});
  ASSERT_TRUE(s.ok()) << s.errorSummary();
  EXPECT_EQ(s.header.geometry.size[2], 2);
  EXPECT_NEAR(s.header.geometry.spacing.z, 10, 1e-6);
  // Rows run along -x, so the normal (row × column) is -z: the higher frame comes first.
  EXPECT_NEAR(s.header.geometry.origin.z, -149, 1e-6);
  EXPECT_NEAR(s.header.geometry.axes[2].z, -1, 1e-9);
  const Volume v = loadVolume(s);
  for (size_t n = 0; n < 2; ++n) EXPECT_EQ(sliceOf(v, s.slices[n].slice), decodeFile(file, static_cast<size_t>(s.slices[n].frame)));
}

TEST(Series, AMissingSliceIsAnErrorOrInterpolatedWhenAllowed) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  testing::TempDir dir;
  copySeries(philips(data), dir.path(), {"I140"});
  const auto refused = assembleDir(dir.path());
  EXPECT_FALSE(refused.ok());
  expectIssue(refused, "missing-slices", Severity::Error);
  EXPECT_NE(findIssue(refused, "missing-slices")->message.find("1 between I130"), std::string::npos)
      << findIssue(refused, "missing-slices")->message;

  AssembleOptions options;
  options.ordering.allowMissingSlices = true;
  const auto filled = assembleDir(dir.path(), options);
  ASSERT_TRUE(filled.ok()) << filled.errorSummary();
  expectIssue(filled, "missing-slices", Severity::Warning);
  EXPECT_EQ(filled.header.geometry.size[2], 28);
  EXPECT_EQ(filled.slices.size(), 27u);
  const Volume v = loadVolume(filled);
  const auto below = decodeFile(dir / "I130"), above = decodeFile(dir / "I150");
  const auto gap = sliceOf(v, 13);
  for (size_t i = 0; i < gap.size(); i += 4099) EXPECT_EQ(gap[i], std::lround(0.5 * below[i] + 0.5 * above[i])) << i;
}

TEST(Series, ACopiedFileIsADuplicateDroppedWithAWarning) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  testing::TempDir dir;
  copySeries(philips(data), dir.path());
  fs::copy_file(dir / "I10", dir / "I10-again");
  const auto s = assembleDir(dir.path());
  ASSERT_TRUE(s.ok()) << s.errorSummary();
  expectIssue(s, "duplicate-position", Severity::Warning);
  EXPECT_EQ(s.header.geometry.size[2], 28);
}

TEST(Series, SamePositionWithOtherPixelsIsAnErrorAndSamePixelsAWarning) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  testing::TempDir dir;
  copySeries(philips(data), dir.path());
  writeVariant(dir / "I60", dir / "I60-same-pixels", false);
  const auto same = assembleDir(dir.path());
  ASSERT_TRUE(same.ok()) << same.errorSummary();
  expectIssue(same, "duplicate-position", Severity::Warning);

  writeVariant(dir / "I60", dir / "I60-other-pixels", true);
  const auto other = assembleDir(dir.path());
  EXPECT_FALSE(other.ok());
  expectIssue(other, "duplicate-position", Severity::Error);
  EXPECT_NE(other.errorSummary().find("I60-other-pixels"), std::string::npos) << other.errorSummary();
}

TEST(Series, UnreadableDicomIsAnErrorButOtherFilesOnlyAWarning) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  testing::TempDir dir;
  copySeries(philips(data), dir.path());
  testing::writeFile(dir / "notes.txt", "scanned on Tuesday\n");
  const auto withText = assembleDir(dir.path());
  ASSERT_TRUE(withText.ok()) << withText.errorSummary();
  expectIssue(withText, "not-dicom", Severity::Warning);

  testing::writeFile(dir / "I290", testing::readFile(dir / "I10").substr(0, 1500));
  const auto truncated = assembleDir(dir.path());
  EXPECT_FALSE(truncated.ok());
  expectIssue(truncated, "unreadable", Severity::Error);
  EXPECT_NE(findIssue(truncated, "unreadable")->message.find("I290"), std::string::npos);
}

TEST(Series, NothingToAssembleIsAnError) {
  testing::TempDir dir;
  expectIssue(assembleDir(dir.path()), "no-instances", Severity::Error);
  testing::writeFile(dir / "readme.txt", "no images here");
  const auto s = assembleDir(dir.path());
  expectIssue(s, "no-instances", Severity::Error);
  EXPECT_THROW(loadVolume(s), Error);
}

TEST(Series, CollectFilesRecursesAndNamesMissingPaths) {
  testing::TempDir dir;
  fs::create_directories(dir / "a/b");
  testing::writeFile(dir / "a/b/x", "1");
  testing::writeFile(dir / "y", "2");
  testing::writeFile(dir / "DICOMDIR", "3");
  const auto files = collectFiles({dir.path(), dir / "y"});
  EXPECT_EQ(files, (std::vector<fs::path>{dir / "a/b/x", dir / "y"}));
  try {
    collectFiles({dir / "absent"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_EQ(e.where(), (dir / "absent").string());
  }
}

TEST(Series, LooksLikeDicomSniffsPreambleAndBareDatasets) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  EXPECT_TRUE(looksLikeDicom(philips(data) / "I10"));
  EXPECT_FALSE(looksLikeDicom(data / "INDEX.md"));
  for (const auto& e : fs::directory_iterator(data / "legacy-headers"))
    if (e.path().extension() != ".md" && e.path().extension() != ".txt") {
      EXPECT_TRUE(looksLikeDicom(e.path())) << e.path();
    }
}

TEST(Series, VolumeRoundTripsThroughNrrd) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const auto s = assembleDir(data / "ct-headneck-jaw-subset/series");
  const Volume v = loadVolume(s);
  testing::TempDir dir;
  writeNrrd(v, dir / "jaw.nrrd");
  const Volume back = readNrrd(dir / "jaw.nrrd").volume;
  EXPECT_EQ(back.size, v.size);
  EXPECT_EQ(back.hu, v.hu);
  EXPECT_NEAR(norm(back.origin - v.origin), 0, 1e-12);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(back.spacing[a], v.spacing[a], 1e-12);
    EXPECT_NEAR(norm(back.axes[a] - v.axes[a]), 0, 1e-12);
  }
}

}  // namespace
}  // namespace divitor::dicom
