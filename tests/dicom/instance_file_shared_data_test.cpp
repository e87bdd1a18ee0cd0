// Every file of ../shared/data is read or refused with the error its README leads to
// expect; header values are checked against the facts the READMEs list.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/dicom/instance_file.h"
#include "core/error/error.h"
#include "tests/dicom/dicom_test_support.h"

namespace divitor::dicom {
namespace {

namespace fs = std::filesystem;
using test::decodeAll;

class SharedData : public ::testing::Test {
 protected:
  void SetUp() override { test::quietDcmtk(); }
};

bool isDataFile(const fs::path& p) {
  const std::string name = p.filename().string();
  return fs::is_regular_file(p) && p.extension() != ".md" && p.extension() != ".txt";
}

// Every file under dir but the real crowns' meshes (real-crowns-case0 holds OBJ meshes to
// build casts from, not DICOM: tests/phantom reads them).
std::vector<fs::path> filesUnder(const fs::path& dir) {
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    if (it->is_directory() && it->path().filename() == "real-crowns-case0") {
      it.disable_recursion_pending();
      continue;
    }
    if (isDataFile(it->path())) files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

void expectVec(const std::optional<Vec3>& v, double x, double y, double z, double tol = 1e-6) {
  ASSERT_TRUE(v.has_value());
  EXPECT_NEAR(v->x, x, tol);
  EXPECT_NEAR(v->y, y, tol);
  EXPECT_NEAR(v->z, z, tol);
}

void expectOrientation(const std::optional<std::array<double, 6>>& o, std::array<double, 6> expected) {
  ASSERT_TRUE(o.has_value());
  for (size_t i = 0; i < 6; ++i) EXPECT_NEAR((*o)[i], expected[i], 1e-7) << "component " << i;
}

void expectSpacing(const InstanceHeader& in, double s) {
  ASSERT_TRUE(in.pixelSpacing.has_value());
  EXPECT_DOUBLE_EQ((*in.pixelSpacing)[0], s);
  EXPECT_DOUBLE_EQ((*in.pixelSpacing)[1], s);
}

// The error a file gives when opened and all its frames decoded, "" when it reads.
std::string errorOf(const fs::path& path, ErrorKind* kind = nullptr) {
  try {
    const InstanceFile file = InstanceFile::open(path);
    decodeAll(file);
    return "";
  } catch (const Error& e) {
    if (kind) *kind = e.kind();
    return e.what();
  }
}

TEST_F(SharedData, EveryImageFileIsReadOrRefusedWithADivitorError) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  int read = 0, refused = 0;
  for (const auto& path : filesUnder(data)) {
    try {
      const InstanceFile file = InstanceFile::open(path);
      decodeAll(file);
      ++read;
    } catch (const Error& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << "error does not name the file: " << e.what();
    }
  }
  // 132 DICOM files (INDEX.md); the refusals are the bad inputs and non-image legacy files.
  EXPECT_EQ(read + refused, 132);
  EXPECT_EQ(refused, 12);
}

TEST_F(SharedData, BadInputsAreRefusedWithTheExpectedError) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const fs::path dir = data / "bad-inputs";
  const std::map<std::string, std::string> expected = {
      {"2026-05-26-oob-monochrome-65535.dcm", "(0028,0010) Rows x (0028,0011) Columns: one frame would take 8589672450 bytes"},
      {"GH178.dcm", "(7FE0,0010) PixelData: missing"},
      {"GH223.dcm", "(0028,0010) Rows: missing"},
      {"JPEG2000-embedded-sequence-delimiter.dcm", "JPEG 2000 pixel data: corrupt header"},
      {"MR_truncated.dcm", "cannot be parsed as DICOM"},
      {"badVR.dcm", "(0028,0008) NumberOfFrames: '1A'"},
      {"dwv-test_no-number-rows.dcm", "(0028,0010) Rows: missing"},
      {"meta_missing_tsyntax.dcm", "(0028,0010) Rows: missing"},
      {"no-pixel-data.dcm", "(0028,0010) Rows: missing"},
      {"no_meta_group_length.dcm", "(0028,0010) Rows: missing"},
      {"rtplan_truncated.dcm", "cannot be parsed as DICOM"},
  };
  for (const auto& [name, message] : expected) {
    ErrorKind kind = ErrorKind::Internal;
    const std::string error = errorOf(dir / name, &kind);
    EXPECT_NE(error.find(message), std::string::npos) << name << ": got '" << error << "'";
    EXPECT_EQ(kind, ErrorKind::BadInput) << name;
  }
}

TEST_F(SharedData, BigEndianFileWithUndefinedLengthPrivateSequencesIsRead) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const InstanceFile file = InstanceFile::open(data / "bad-inputs/GH177_D_CLUNIE_CT1_IVRLE_BigEndian_undefined_length.dcm");
  const InstanceHeader& in = file.header().instances.at(0);
  EXPECT_EQ(in.transferSyntaxUid, "1.2.840.10008.1.2.2");
  EXPECT_EQ(file.header().equipment.manufacturer, "GE MEDICAL SYSTEMS");
  EXPECT_EQ(in.pixel.rows, 512);
  const auto hu = decodeAll(file);
  EXPECT_LT(*std::min_element(hu[0].begin(), hu[0].end()), -900);  // air around the head
}

TEST_F(SharedData, JpegWithEmbeddedDelimiterReadsItsHeaderButRefusesItsPixels) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const InstanceFile file = InstanceFile::open(data / "bad-inputs/JPEG2000-embedded-sequence-delimiter.dcm");
  EXPECT_EQ(file.header().instances[0].pixel.rows, 1024);
  EXPECT_EQ(file.header().instances[0].pixel.columns, 256);
  std::vector<int16_t> hu(1024 * 256);
  EXPECT_THROW(file.decodeHu(0, hu), Error);
}

TEST_F(SharedData, AcrNemaSiemensCtUsesRetiredGeometryAndRecordsWhatIsMissing) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const InstanceFile file = InstanceFile::open(data / "legacy-headers/CT_Implicit_Little_Headless_Retired.dcm");
  const GenericHeader& h = file.header();
  const InstanceHeader& in = h.instances.at(0);
  EXPECT_EQ(h.equipment.manufacturer, "SIEMENS");
  EXPECT_EQ(h.equipment.model, "SOMATOM PLUS 4");
  EXPECT_EQ(h.equipment.softwareVersions, "VB20A");
  EXPECT_EQ(h.series.modality, "CT");
  EXPECT_EQ(in.pixel.rows, 512);
  EXPECT_EQ(in.pixel.bitsAllocated, 16);
  EXPECT_EQ(in.pixel.bitsStored, 12);
  EXPECT_EQ(in.pixel.highBit, 11);
  EXPECT_FALSE(in.pixel.isSigned);
  EXPECT_EQ(in.pixel.photometric, "");  // missing, not invented
  expectVec(in.position, -80.30762, -111.3076, 52.0);
  EXPECT_EQ(in.positionSource, GeometrySource::RetiredAcrNema);
  expectOrientation(in.orientation, {1, 0, 0, 0, 1, 0});
  EXPECT_EQ(in.orientationSource, GeometrySource::RetiredAcrNema);
  expectSpacing(in, 0.384766);
  EXPECT_EQ(in.pixelSpacingSource, GeometrySource::Standard);
  EXPECT_DOUBLE_EQ(*in.sliceThickness, 2.0);
  EXPECT_DOUBLE_EQ(*in.sliceLocation, 52.0);  // retired Location (0020,0050)
  EXPECT_DOUBLE_EQ(in.rescale.intercept, -1024.0);
  EXPECT_DOUBLE_EQ(in.rescale.slope, 1.0);
  EXPECT_TRUE(in.rescale.present);
  EXPECT_EQ(in.sopInstanceUid, "");
  EXPECT_EQ(h.study.instanceUid, "");
  EXPECT_EQ(in.transferSyntaxUid, "1.2.840.10008.1.2");
  EXPECT_TRUE(in.window.center.has_value());  // two-valued: the first is taken
  const auto has = [&](const std::string& code) {
    return std::any_of(h.warnings.begin(), h.warnings.end(), [&](const std::string& w) { return w.rfind(code, 0) == 0; });
  };
  EXPECT_TRUE(has("no-meta-header"));
  EXPECT_TRUE(has("no-photometric"));
  const auto hu = decodeAll(file);
  EXPECT_GE(*std::min_element(hu[0].begin(), hu[0].end()), -1024);  // unsigned 12-bit, intercept -1024
  EXPECT_LE(*std::max_element(hu[0].begin(), hu[0].end()), 4095 - 1024);
}

TEST_F(SharedData, HeadlessLegacyDatasets) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const InstanceFile cr = InstanceFile::open(data / "legacy-headers/CR-MONO1-10-chest");
  EXPECT_EQ(cr.header().series.modality, "CR");
  EXPECT_EQ(cr.header().equipment.manufacturer, "FUJI PHOTO FILM CO. LTD.");
  EXPECT_EQ(cr.header().instances[0].pixel.photometric, "MONOCHROME1");
  EXPECT_EQ(cr.header().instances[0].pixel.rows, 440);
  EXPECT_EQ(cr.header().instances[0].pixel.bitsStored, 10);
  const auto crHu = decodeAll(cr);
  EXPECT_LT(*std::max_element(crHu[0].begin(), crHu[0].end()), 1024);  // 10 bits stored
  const InstanceFile ot = InstanceFile::open(data / "legacy-headers/OT_Implicit_Little_Headless.dcm");
  EXPECT_EQ(ot.header().series.modality, "OT");
  EXPECT_EQ(ot.header().equipment.manufacturer, "Philips Medical Systems");
  EXPECT_EQ(ot.header().instances[0].pixel.bitsAllocated, 8);
  EXPECT_FALSE(ot.header().instances[0].position.has_value());
  EXPECT_EQ(ot.header().instances[0].positionSource, GeometrySource::Missing);
  EXPECT_NE(errorOf(data / "legacy-headers/ExplVR_LitEndNoMeta.dcm").find("(0028,0010) Rows: missing"), std::string::npos);
}

TEST_F(SharedData, PhilipsPhantomSeries) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const auto files = filesUnder(data / "ct-philips-head-phantom-5mm/series-2010-std-brain-5mm");
  ASSERT_EQ(files.size(), 28u);
  std::vector<double> z;
  for (const auto& path : files) {
    const InstanceFile file = InstanceFile::open(path);
    const GenericHeader& h = file.header();
    const InstanceHeader& in = h.instances.at(0);
    EXPECT_EQ(h.equipment.manufacturer, "Philips");
    EXPECT_EQ(h.equipment.model, "Ingenuity CT");
    EXPECT_EQ(h.equipment.softwareVersions, "4.1");
    EXPECT_EQ(h.equipment.stationName, "CT4");
    EXPECT_EQ(h.series.number, 201);
    EXPECT_EQ(h.series.description, "STD BRAIN 5MM");
    EXPECT_EQ(in.sopClassUid, "1.2.840.10008.5.1.4.1.1.2");
    EXPECT_EQ(in.transferSyntaxUid, "1.2.840.10008.1.2.1");
    EXPECT_EQ(in.pixel.rows, 512);
    EXPECT_EQ(in.pixel.columns, 512);
    EXPECT_EQ(in.pixel.bitsStored, 12);
    EXPECT_FALSE(in.pixel.isSigned);
    EXPECT_EQ(in.pixel.photometric, "MONOCHROME2");
    EXPECT_DOUBLE_EQ(in.rescale.intercept, -1024);
    expectSpacing(in, 0.451171875);
    expectOrientation(in.orientation, {1, 0, 0, 0, 1, 0});
    ASSERT_TRUE(in.position);
    EXPECT_DOUBLE_EQ(in.position->x, -115.5);
    EXPECT_DOUBLE_EQ(in.position->y, -1.85);
    EXPECT_DOUBLE_EQ(*in.sliceLocation, in.position->z);
    EXPECT_DOUBLE_EQ(*in.gantryTilt, 0.0);
    EXPECT_TRUE(h.privateElements.count("01F1,0010")) << "ELSCINT1 private creator kept";
    if (h.privateElements.count("01F1,0010")) {
      EXPECT_EQ(h.privateElements.at("01F1,0010"), "ELSCINT1");
    }
    z.push_back(in.position->z);
  }
  std::sort(z.begin(), z.end());
  EXPECT_NEAR(z.front(), 696.21, 1e-9);
  EXPECT_NEAR(z.back(), 831.21, 1e-9);
  for (size_t i = 1; i < z.size(); ++i) EXPECT_NEAR(z[i] - z[i - 1], 5.0, 1e-6);
  const InstanceFile scout = InstanceFile::open(data / "ct-philips-head-phantom-5mm/series-1000-localizer/I10");
  EXPECT_EQ(scout.header().series.number, 100);
  EXPECT_EQ(scout.header().instances[0].pixel.rows, 256);
  EXPECT_EQ(scout.header().instances[0].pixel.columns, 512);
  expectOrientation(scout.header().instances[0].orientation, {0, 1, 0, 0, 0, -1});
}

TEST_F(SharedData, HeadNeckJawSubset) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const auto files = filesUnder(data / "ct-headneck-jaw-subset/series");
  ASSERT_EQ(files.size(), 30u);
  for (const auto& path : files) {
    const InstanceFile file = InstanceFile::open(path);
    const GenericHeader& h = file.header();
    const InstanceHeader& in = h.instances.at(0);
    const int n = std::stoi(path.stem().string().substr(4));  // IMG_000NN
    EXPECT_EQ(h.equipment.manufacturer, "Picker International, Inc. PQ2000");
    EXPECT_EQ(h.equipment.model, "CERR");
    EXPECT_EQ(in.transferSyntaxUid, "1.2.840.10008.1.2");
    EXPECT_EQ(in.pixel.rows, 511);
    EXPECT_EQ(in.pixel.columns, 511);
    EXPECT_EQ(in.instanceNumber, 1);
    EXPECT_FALSE(h.series.number.has_value()) << "empty SeriesNumber stays missing";
    expectSpacing(in, 1.0);
    expectVec(in.position, 1, -511, -3.0 * n);
    EXPECT_DOUBLE_EQ(in.rescale.intercept, -1024);
    EXPECT_TRUE(in.pixel.bitsStored == 12 || in.pixel.bitsStored == 13);
  }
  const InstanceFile file = InstanceFile::open(files.front());
  const auto hu = decodeAll(file);
  EXPECT_EQ(hu[0].size(), 511u * 511u);
}

TEST_F(SharedData, GeGantryTiltSeries) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const auto files = filesUnder(data / "ct-ge-head-gantry-tilt/series-2");
  ASSERT_EQ(files.size(), 28u);
  for (size_t i = 0; i < files.size(); ++i) {
    const InstanceFile file = InstanceFile::open(files[i]);
    const InstanceHeader& in = file.header().instances.at(0);
    EXPECT_EQ(file.header().equipment.model, "HiSpeed Dual");
    EXPECT_DOUBLE_EQ(*in.gantryTilt, 18.5);
    expectOrientation(in.orientation, {1, 0, 0, 0, 0.9483237, -0.3173047});
    expectSpacing(in, 0.4882812);
    EXPECT_TRUE(in.pixel.isSigned);
    EXPECT_DOUBLE_EQ(in.rescale.intercept, 0);
    EXPECT_DOUBLE_EQ(*in.sliceThickness, i < 14 ? 4.0 : 7.0);
    ASSERT_TRUE(in.position);
    EXPECT_DOUBLE_EQ(in.position->x, -125.0);
    EXPECT_NEAR(in.position->y, -123.5404569, 1e-6);
    if (i == 0) {
      EXPECT_NEAR(in.position->z, 5.836, 1e-3);
    }
    if (i == 27) {
      EXPECT_NEAR(in.position->z, 157.776, 1e-3);
    }
  }
}

TEST_F(SharedData, EnhancedCtFramesFromFunctionalGroups) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const fs::path dir = data / "ct-enhanced-multiframe";
  std::vector<std::vector<int16_t>> reference;
  for (const char* name : {"CT0012.explicit_little_endian.dcm", "CT0012.not_fragmented_bot_rle.dcm",
                           "CT0012.fragmented_no_bot_jpeg_lossless.70.dcm"}) {
    SCOPED_TRACE(name);
    const InstanceFile file = InstanceFile::open(dir / name);
    const GenericHeader& h = file.header();
    ASSERT_EQ(file.frameCount(), 2u);
    EXPECT_EQ(h.equipment.manufacturer, "Acme Medical Devices");
    EXPECT_EQ(h.equipment.model, "Super Dooper Scanner");
    for (size_t f = 0; f < 2; ++f) {
      const InstanceHeader& in = h.instances[f];
      EXPECT_EQ(in.frame, static_cast<int>(f));
      EXPECT_EQ(in.sopClassUid, "1.2.840.10008.5.1.4.1.1.2.1");
      expectVec(in.position, 99.5, -301.5, f == 0 ? -159.0 : -149.0);
      EXPECT_EQ(in.positionSource, GeometrySource::FunctionalGroups);
      expectOrientation(in.orientation, {-1, 0, 0, 0, 1, 0});
      EXPECT_EQ(in.orientationSource, GeometrySource::FunctionalGroups);
      expectSpacing(in, 0.388672);
      EXPECT_EQ(in.pixelSpacingSource, GeometrySource::FunctionalGroups);
      EXPECT_DOUBLE_EQ(*in.sliceThickness, 10.0);
      EXPECT_TRUE(in.rescale.present);
      EXPECT_DOUBLE_EQ(in.rescale.intercept, -1024);
      EXPECT_DOUBLE_EQ(in.rescale.slope, 1);
    }
    const auto hu = decodeAll(file);
    if (reference.empty()) {
      reference = hu;
    } else {
      EXPECT_TRUE(hu == reference) << "decoded pixels differ from the native encoding";
    }
  }
  EXPECT_NE(reference[0], reference[1]);
}

TEST_F(SharedData, FragmentedJpegWithoutOffsetTableDecodesFramesInAnyOrder) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const fs::path dir = data / "ct-enhanced-multiframe";
  const auto reference = decodeAll(InstanceFile::open(dir / "CT0012.explicit_little_endian.dcm"));
  const InstanceFile file = InstanceFile::open(dir / "CT0012.fragmented_no_bot_jpeg_lossless.70.dcm");
  std::vector<int16_t> hu(512 * 512);
  file.decodeHu(1, hu);  // second frame first: its fragments must be found
  EXPECT_EQ(hu, reference[1]);
  file.decodeHu(0, hu);
  EXPECT_EQ(hu, reference[0]);
}

struct VendorFacts {
  const char* file;
  const char* manufacturer;
  const char* model;
  const char* transferSyntax;
  int rows, columns, bitsAllocated, bitsStored;
  bool isSigned;
  double slope, intercept;
  double spacing;  // 0: absent
};

TEST_F(SharedData, VendorSingles) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const char* jpll = "1.2.840.10008.1.2.4.70";
  const char* ele = "1.2.840.10008.1.2.1";
  const VendorFacts facts[] = {
      {"2020-09-11-Christopher-ELSCINT1-Raw.dcm", "Philips", "iCT 256", ele, 512, 512, 16, 12, false, 1, -1024, 0.642578125},
      {"2024-05-30-GuillemVela.dcm", "XEOS MEDICAL NV", "XEOS AURA 10 PET/CT Model A", jpll, 1024, 1024, 16, 16, false, 1, -1000, 0.1},
      {"CT2_JPLL", "TOSHIBA", "Xpress/GX", jpll, 512, 512, 16, 16, true, 1, 0, 0.468},
      {"CT_Explicit_Little.dcm", "Picker International, Inc.", "PQ5000", ele, 512, 512, 16, 16, true, 1, 0, 0.46875},
      {"CT_JPEG70.dcm", "GE MEDICAL SYSTEMS", "HiSpeed", jpll, 400, 512, 16, 16, true, 1, 0, 1},
      {"GH1308.dcm", "GE MEDICAL SYSTEMS", "Optima CT520 Series", ele, 512, 512, 16, 16, true, 1, -1024, 0.253906},
      {"GH1728.dcm", "", "", ele, 568, 652, 16, 16, false, 1, -1024, 0.48615400416544},
      {"GH342.dcm", "Philips", "Ingenuity Flex", ele, 512, 512, 16, 12, false, 1, -1024, 0.9765625},
      {"IM-0001-0001-0001.dcm", "Philips", "Ingenuity CT", jpll, 512, 512, 16, 12, false, 1, -1024, 0.291015625},
      {"SignedCT.dcm", "GE MEDICAL SYSTEMS", "BrightSpeed", ele, 512, 512, 16, 16, true, 1, -1024, 0.646484},
      {"gdcm-CT-MONO2-8-abdo.dcm", "FUJI", "", "1.2.840.10008.1.2", 512, 512, 8, 8, false, 1, 0, 0},
  };
  for (const auto& f : facts) {
    SCOPED_TRACE(f.file);
    const InstanceFile file = InstanceFile::open(data / "ct-vendor-singles" / f.file);
    const GenericHeader& h = file.header();
    const InstanceHeader& in = h.instances.at(0);
    EXPECT_EQ(h.series.modality, "CT");
    EXPECT_EQ(h.equipment.manufacturer, f.manufacturer);
    EXPECT_EQ(h.equipment.model, f.model);
    EXPECT_EQ(in.transferSyntaxUid, f.transferSyntax);
    EXPECT_EQ(in.pixel.rows, f.rows);
    EXPECT_EQ(in.pixel.columns, f.columns);
    EXPECT_EQ(in.pixel.bitsAllocated, f.bitsAllocated);
    EXPECT_EQ(in.pixel.bitsStored, f.bitsStored);
    EXPECT_EQ(in.pixel.isSigned, f.isSigned);
    EXPECT_DOUBLE_EQ(in.rescale.slope, f.slope);
    EXPECT_DOUBLE_EQ(in.rescale.intercept, f.intercept);
    if (f.spacing > 0) {
      expectSpacing(in, f.spacing);
    } else {
      EXPECT_FALSE(in.pixelSpacing.has_value());
    }
    const auto hu = decodeAll(file);
    EXPECT_EQ(hu[0].size(), static_cast<size_t>(f.rows) * static_cast<size_t>(f.columns));
  }
  const auto orientationOf = [&](const char* name) {
    return InstanceFile::open(data / "ct-vendor-singles" / name).header().instances[0].orientation;
  };
  expectOrientation(orientationOf("2024-05-30-GuillemVela.dcm"), {1, 0, 0, 0, 0, -1});
  expectOrientation(orientationOf("GH1728.dcm"), {0, 1, 0, 0, 0, -1});
  expectOrientation(orientationOf("CT_JPEG70.dcm"), {1, 0, 0, 0, 0, -1});
  const auto tilted = orientationOf("GH1308.dcm");
  ASSERT_TRUE(tilted);
  EXPECT_NEAR((*tilted)[4], 0.995, 1e-3);
  EXPECT_NEAR((*tilted)[5], -0.096, 1e-3);

  const InstanceFile abdo = InstanceFile::open(data / "ct-vendor-singles/gdcm-CT-MONO2-8-abdo.dcm");
  ASSERT_EQ(abdo.header().warnings.size(), 1u);
  EXPECT_NE(abdo.header().warnings[0].find("invalid-vm"), std::string::npos);
  EXPECT_NE(abdo.header().warnings[0].find("(0028,0030) PixelSpacing"), std::string::npos);
  const InstanceFile xeos = InstanceFile::open(data / "ct-vendor-singles/2024-05-30-GuillemVela.dcm");
  EXPECT_EQ(xeos.header().privateElements.at("8E05,0010"), "XEOS_Attributes");
  EXPECT_EQ(xeos.header().privateElements.at("8E05,1006"), "INFERIOR\\LEFT\\RIGHT\\SUPERIOR");
}

TEST_F(SharedData, SignedGeCtDecodesNegativeStoredValues) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const auto hu = decodeAll(InstanceFile::open(data / "ct-vendor-singles/SignedCT.dcm"));
  EXPECT_LT(*std::min_element(hu[0].begin(), hu[0].end()), -1024);  // stored < 0 with intercept -1024
  EXPECT_GT(*std::max_element(hu[0].begin(), hu[0].end()), 0);
}

TEST_F(SharedData, MemoryBufferGivesTheSameHeaderAndPixelsAsTheFile) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  const fs::path path = data / "ct-vendor-singles/GH1308.dcm";
  const InstanceFile fromFile = InstanceFile::open(path);
  const auto bytes = test::fileBytes(path);
  const InstanceFile fromMemory = InstanceFile::fromBuffer(bytes, "memory");
  GenericHeader a = fromFile.header();
  GenericHeader b = fromMemory.header();
  EXPECT_EQ(b.instances[0].fileName, "");
  b.instances[0].fileName = a.instances[0].fileName;
  EXPECT_TRUE(a == b);
  EXPECT_EQ(decodeAll(fromFile), decodeAll(fromMemory));
}

TEST_F(SharedData, DeferredPixelDataIsReadOnlyWhenDecodedAndEagerNeedsNoFile) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  testing::TempDir dir;
  const fs::path copy = dir / "slice.dcm";
  fs::copy_file(data / "ct-vendor-singles/SignedCT.dcm", copy);
  const InstanceFile eager = InstanceFile::open(copy, PixelLoad::Eager);
  const InstanceFile deferred = InstanceFile::open(copy, PixelLoad::Deferred);
  fs::remove(copy);
  const auto hu = decodeAll(eager);
  EXPECT_EQ(hu[0].size(), 512u * 512u);
  std::vector<int16_t> out(512 * 512);
  EXPECT_THROW(deferred.decodeHu(0, out), Error);  // the deferred pixels went with the file
}

}  // namespace
}  // namespace divitor::dicom
