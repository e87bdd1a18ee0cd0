// The manifest's measurements are measurements.xml's, one for one.
#include "core/render/manifest_measurements.h"

#include <gtest/gtest.h>

#include "core/error/error.h"
#include "core/ortho/measurements_xml.h"
#include "tests/testing/testing.h"

namespace divitor::render {
namespace {

ortho::Measurement value(const std::string& name, const std::string& arch, int fdi, const std::string& unit, double v) {
  ortho::Measurement m;
  m.name = name;
  m.arch = arch;
  m.fdi = fdi;
  m.unit = unit;
  m.value = v;
  m.landmarks.push_back({"mesial-contact", fdi ? fdi : 11, 0, {1, 2, 3}});
  return m;
}

ortho::Measurement absent(const std::string& name, const std::string& arch, int fdi, const std::string& why) {
  ortho::Measurement m;
  m.name = name;
  m.arch = arch;
  m.fdi = fdi;
  m.unit = "mm";
  m.absentReason = why;
  return m;
}

TEST(ManifestMeasurements, EveryValueAndEveryAbsenceOfMeasurementsXml) {
  testing::TempDir tmp;
  ortho::ExamMeasurements exam;
  exam.maxillary.emplace();
  exam.maxillary->arch = batch::Arch::Maxillary;
  exam.maxillary->values = {value("mesiodistal-width", "maxillary", 16, "mm", 10.1364),
                            absent("crown-height", "maxillary", 16, "no cervical cut"),
                            value("inter-molar-width", "maxillary", 0, "mm", 45.2)};
  exam.mandible.emplace();
  exam.mandible->arch = batch::Arch::Mandible;
  exam.mandible->values = {absent("inter-canine-width", "mandible", 0, "tooth 33 missing")};
  exam.bolton = {value("bolton-overall", "both", 0, "%", 91.4321)};
  ortho::writeMeasurementsXml(exam, tmp / "measurements.xml");

  const auto got = readManifestMeasurements(tmp / "measurements.xml");
  const std::vector<protocol::Measurement> expected{
      {"mesiodistal-width", "10.136", "mm", 16, "maxillary", ""},
      {"crown-height", "", "mm", 16, "maxillary", "no cervical cut"},
      {"inter-molar-width", "45.200", "mm", 0, "maxillary", ""},
      {"inter-canine-width", "", "mm", 0, "mandible", "tooth 33 missing"},
      {"bolton-overall", "91.43", "%", 0, "both", ""}};
  EXPECT_EQ(got, expected);
}

TEST(ManifestMeasurements, ABrokenFileIsBadInputNamingIt) {
  testing::TempDir tmp;
  for (const std::string& xml : {std::string("<measurements"), std::string("<other format=\"divitor-measurements\"/>"),
                                 std::string("<measurements format=\"divitor-measurements\"><exam>"
                                             "<measurement name=\"bolton-overall\" unit=\"%\"/></exam></measurements>")}) {
    testing::writeFile(tmp / "measurements.xml", xml);
    try {
      readManifestMeasurements(tmp / "measurements.xml");
      ADD_FAILURE() << "accepted " << xml;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(std::string(e.what()).find("measurements.xml"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace divitor::render
