#include "core/dicom/series_xml.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/dicom/instance_file.h"
#include "core/error/error.h"
#include "tests/dicom/dicom_test_support.h"

namespace divitor::dicom {
namespace {

GenericHeader fullHeader() {
  GenericHeader h;
  h.specificCharacterSet = "ISO_IR 100";
  h.patient = {"P-1", "M\xC3\xBCller^J\xC3\xBCrgen", "19700101", "M"};
  h.study = {"1.2.3", "S1", "20260101", "101010.5", "quotes \" and <tags> & 'apostrophes'", "ACC1", "Dr^Who"};
  h.series = {"1.2.3.4", "CT", "tab\there, newline\nthere, cr\rthere", "PROTO", "HEAD", "20260102", "111111", 42};
  h.equipment = {"ACME", "Model 1", "ST1", "1.0\\2.0", "Lab"};
  h.geometry.valid = true;
  h.geometry.size = {512, 511, 30};
  h.geometry.spacing = {0.1, 1.0 / 3.0, 3.0000000000000004};
  h.geometry.origin = {-161.399994, 1e-300, -0.0};
  h.geometry.axes = {Vec3{1, 0, 0}, Vec3{0, 0.9483237, -0.3173047}, Vec3{0, 0.3173047, 0.9483237}};
  h.geometry.gantryTilt = 18.5;
  InstanceHeader a;
  a.sopInstanceUid = "1.2.3.4.5";
  a.sopClassUid = "1.2.840.10008.5.1.4.1.1.2";
  a.transferSyntaxUid = "1.2.840.10008.1.2.4.90";
  a.fileName = "I10";
  a.frame = 1;
  a.instanceNumber = -7;
  a.acquisitionDate = "20260101";
  a.position = Vec3{std::nextafter(1.0, 2.0), -511, 123456789.123456789};
  a.positionSource = GeometrySource::FunctionalGroups;
  a.orientation = std::array<double, 6>{-1, 0, 0, 0, 1, 0};
  a.orientationSource = GeometrySource::RetiredAcrNema;
  a.pixelSpacing = std::array<double, 2>{0.451171875, std::numeric_limits<double>::min()};
  a.pixelSpacingSource = GeometrySource::ImagerPixelSpacing;
  a.sliceLocation = -84;
  a.sliceThickness = 2.5;
  a.pixel = {512, 511, 16, 12, 11, true, 1, "MONOCHROME2"};
  a.rescale = {2.0002442, -4047, true, "HU"};
  a.window = {Window{40, std::nullopt}};
  InstanceHeader b;  // everything optional absent
  b.positionSource = GeometrySource::SliceLocation;
  b.sliceLocation = 3;
  h.instances = {a, b};
  h.privateElements = {{"0009,0010", "GEMS_IDEN_01"}, {"0043,1028", "01abff00"}, {"7FE1,0010", ""}};
  h.management = {"EX-1", "Clinic <A>", "2026-12-13T07:00:00Z", "CT01", "maxillary"};
  h.warnings = {"uneven-spacing: a & b", "no-photometric: x"};
  return h;
}

TEST(SeriesXml, RoundTripIsIdentical) {
  const GenericHeader h = fullHeader();
  const std::string xml = seriesXmlString(h);
  const GenericHeader back = parseSeriesXml(xml, "series.xml");
  EXPECT_TRUE(back == h) << xml;
  EXPECT_EQ(seriesXmlString(back), xml);
  EXPECT_EQ(std::signbit(back.geometry.origin.z), true);
}

TEST(SeriesXml, EmptyHeaderRoundTrips) {
  const GenericHeader h;
  EXPECT_TRUE(parseSeriesXml(seriesXmlString(h), "x") == h);
}

TEST(SeriesXml, RealHeadersRoundTripThroughAFile) {
  DIVITOR_REQUIRE_SHARED_DATA(data);
  test::quietDcmtk();
  testing::TempDir dir;
  for (const char* name : {"ct-vendor-singles/GH1308.dcm", "ct-enhanced-multiframe/CT0012.explicit_little_endian.dcm",
                           "legacy-headers/CT_Implicit_Little_Headless_Retired.dcm",
                           "ct-vendor-singles/2020-09-11-Christopher-ELSCINT1-Raw.dcm"}) {
    SCOPED_TRACE(name);
    const GenericHeader h = InstanceFile::open(data / name).header();
    writeSeriesXml(h, dir / "series.xml");
    EXPECT_FALSE(std::filesystem::exists(dir / "series.xml.tmp"));
    EXPECT_TRUE(readSeriesXml(dir / "series.xml") == h);
  }
}

std::string errorOf(const std::string& xml) {
  try {
    parseSeriesXml(xml, "/archive/s/series.xml");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << xml;
  return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

int lineOf(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

TEST(SeriesXml, MalformedFilesNameFileLineElementAndAttribute) {
  const std::string good = seriesXmlString(fullHeader());
  EXPECT_NE(errorOf("").find("/archive/s/series.xml:1: malformed XML"), std::string::npos);
  EXPECT_NE(errorOf("<series-header version=\"1\"><patient").find("malformed XML"), std::string::npos);
  EXPECT_NE(errorOf("<other/>").find("root element is <other>"), std::string::npos);
  EXPECT_NE(errorOf(replaced(good, "version=\"1\"", "version=\"9\"")).find("attribute version: '9'"), std::string::npos);

  const std::string badRows = replaced(good, "rows=\"512\"", "rows=\"5x12\"");
  const std::string rowsError = errorOf(badRows);
  EXPECT_NE(rowsError.find("/archive/s/series.xml:" + std::to_string(lineOf(badRows, "5x12")) +
                           ": element <pixel> attribute rows: '5x12' is not an integer"),
            std::string::npos)
      << rowsError;
  EXPECT_NE(errorOf(replaced(good, "source=\"functional-groups\"", "source=\"guess\"")).find("unknown geometry source 'guess'"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(good, "signed=\"true\"", "signed=\"yes\"")).find("attribute signed: 'yes'"), std::string::npos);
  EXPECT_NE(errorOf(replaced(good, "slope=\"2.0002442\"", "")).find("element <rescale> lacks the attribute slope"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(good, "<patient ", "<patients ")).find("lacks the element <patient>"), std::string::npos);
  EXPECT_NE(errorOf(replaced(good, "size=\"512 511 30\"", "size=\"512 511\"")).find("attribute size"), std::string::npos);
  EXPECT_NE(errorOf(replaced(good, "size=\"512 511 30\"", "size=\"512 511 30 4\"")).find("more than 3"), std::string::npos);
  EXPECT_NE(errorOf(replaced(good, "value=\"-1 0 0 0 1 0\"", "value=\"-1 0 0 0 1\"")).find("element <orientation>"),
            std::string::npos);
}

}  // namespace
}  // namespace divitor::dicom
