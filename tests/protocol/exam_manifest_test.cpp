#include "core/protocol/exam_manifest.h"

#include <gtest/gtest.h>

#include "core/archive/sha256.h"
#include "core/error/error.h"
#include "tests/protocol/exam_fixture.h"
#include "tests/testing/testing.h"

namespace divitor::protocol {
namespace {

TEST(ExamManifest, ArtifactNames) {
  for (const char* ok : {"maxillary.stl", "teeth/16.stl", "snapshots/front_1.png", "a", "_x", "measurements.xml"})
    EXPECT_TRUE(isValidArtifactName(ok)) << ok;
  for (const char* bad : {"", "..", "../x", "a/../b", "a//b", "/etc/passwd", ".hidden", "a/.b", "-rf", "a b",
                          "a%2fb", "..%2f..%2fetc", "a\\b", "a/", "x\ny"})
    EXPECT_FALSE(isValidArtifactName(bad)) << bad;
  EXPECT_FALSE(isValidArtifactName(std::string(201, 'a')));
}

TEST(ExamManifest, ScanWriteReadRoundTrip) {
  testing::TempDir tmp;
  const ExamManifest written = testing::writeExamFolder(
      tmp.path(), "E1", {{"maxillary.stl", "solid"}, {"teeth/16.stl", "tooth"}, {"empty.bin", ""}},
      {{"overjet", "3.1", "mm", 0, "", ""}});
  ASSERT_EQ(written.files.size(), 3u);
  EXPECT_EQ(written.files[0].name, "empty.bin");
  EXPECT_EQ(written.files[2].name, "teeth/16.stl");
  EXPECT_EQ(written.files[1].sha256, archive::sha256Hex("solid"));
  EXPECT_EQ(written.files[1].size, 5);
  EXPECT_EQ(readExamManifest(tmp.path() / "E1"), written);
  EXPECT_NE(findArtifact(written, "teeth/16.stl"), nullptr);
  EXPECT_EQ(findArtifact(written, "manifest.xml"), nullptr);
}

TEST(ExamManifest, MeasurementsKeepTheirArchToothValueOrAbsentReason) {
  testing::TempDir tmp;
  const std::vector<Measurement> measured{{"mesiodistal-width", "10.136", "mm", 16, "maxillary", ""},
                                          {"inter-canine-width", "", "mm", 0, "mandible", "tooth 33 missing"},
                                          {"bolton-overall", "91.43", "%", 0, "both", ""},
                                          {"overjet", "3.1", "mm", 0, "", ""}};
  const ExamManifest written = testing::writeExamFolder(tmp.path(), "E1", {{"a.stl", "x"}}, measured);
  const ExamManifest read = readExamManifest(tmp.path() / "E1");
  EXPECT_EQ(read.measurements, measured);
  const std::string xml = examManifestXml(read);
  EXPECT_NE(xml.find("<measurement name=\"mesiodistal-width\" arch=\"maxillary\" tooth=\"16\" value=\"10.136\" unit=\"mm\""),
            std::string::npos) << xml;
  EXPECT_NE(xml.find("absent=\"tooth 33 missing\""), std::string::npos) << xml;
}

TEST(ExamManifest, HostileManifestsAreBadInput) {
  const std::string hash(64, 'a');
  auto doc = [&](const std::string& body) {
    return "<exam-manifest version=\"1\" exam=\"E1\">\n" + body + "\n</exam-manifest>";
  };
  for (const std::string& xml : {
           doc("<file name=\"../../etc/passwd\" size=\"1\" sha256=\"" + hash + "\"/>"),
           doc("<file name=\"/etc/passwd\" size=\"1\" sha256=\"" + hash + "\"/>"),
           doc("<file name=\"manifest.xml\" size=\"1\" sha256=\"" + hash + "\"/>"),
           doc("<file name=\"a\" size=\"-1\" sha256=\"" + hash + "\"/>"),
           doc("<file name=\"a\" size=\"1\" sha256=\"ABC\"/>"),
           doc("<file name=\"a\" size=\"1\" sha256=\"" + hash + "\"/><file name=\"a\" size=\"1\" sha256=\"" + hash + "\"/>"),
           doc("<file name=\"a\" sha256=\"" + hash + "\"/>"),
           doc("<file name=\"a\" size=\"1\" sha256=\"" + hash + "\"><file/></file>"),
           doc("<measurement name=\"w\" value=\"1\" absent=\"why\"/>"),
           doc("<measurement name=\"w\" unit=\"mm\"/>"),
           doc("<measurement name=\"w\" value=\"\"/>"),
           doc("<measurement name=\"w\" absent=\"\"/>"),
           doc("<measurement name=\"w\" tooth=\"99\" value=\"1\"/>"),
           doc("<measurement name=\"w\" arch=\"upper\" value=\"1\"/>"),
           std::string("<exam-manifest version=\"2\" exam=\"E1\"/>"),
           std::string("<exam-manifest version=\"1\" exam=\"..\"/>"),
           std::string("<!DOCTYPE x [<!ENTITY e \"e\">]><exam-manifest version=\"1\" exam=\"E1\"/>"),
           std::string("<exam-manifest version=\"1\" exam=\"E1\">"),
       }) {
    try {
      parseExamManifest(xml, "manifest.xml");
      ADD_FAILURE() << "accepted: " << xml;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("manifest.xml", 0), 0u) << e.what();
    }
  }
}

TEST(ExamManifest, MissingManifestIsIo) {
  testing::TempDir tmp;
  try {
    readExamManifest(tmp.path());
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
  }
}

}  // namespace
}  // namespace divitor::protocol
