// What the writers produce is valid against config/protocol.xsd (checked with xmllint
// when it is installed), so the schema published to clinics says what the server sends.
#include <gtest/gtest.h>

#include "core/protocol/exam_manifest.h"
#include "core/protocol/request_xml.h"
#include "core/protocol/response_xml.h"
#include "tests/testing/testing.h"

namespace divitor::protocol {
namespace {

bool haveXmllint() { return testing::run({"sh", "-c", "command -v xmllint"}).exitCode == 0; }

void expectValid(const std::string& xml, const std::string& what) {
  testing::TempDir tmp;
  testing::writeFile(tmp / "doc.xml", xml);
  const testing::RunResult r = testing::run(
      {"xmllint", "--noout", "--schema", (testing::sourceDir() / "config" / "protocol.xsd").string(), (tmp / "doc.xml").string()});
  EXPECT_EQ(r.exitCode, 0) << what << ":\n" << xml << "\n" << r.err;
}

archive::ExamRecord exam() {
  archive::ExamRecord e;
  e.code = "E2026-0042";
  e.state = archive::ExamState::Finished;
  e.clinic = "clinic-a";
  e.patientId = "P1";
  e.studyDate = "20261201";
  e.receipt = archive::Receipt{"clinic-a", "P1", "Doe^Jane", "20261130", "", "notes"};
  e.supplementary = {{"colour", "blue"}};
  return e;
}

TEST(ProtocolXsd, WrittenDocumentsAreValid) {
  ASSERT_TRUE(haveXmllint()) << "xmllint (libxml2-utils, installed by scripts/setup) not found";
  QueryExamsRequest q;
  q.code = "E1";
  q.dateFrom = "20260101";
  q.state = archive::ExamState::Queued;
  q.limit = 10;
  expectValid(requestXml(q), "query-exams");
  expectValid(requestXml(ExamManifestRequest{"E1"}), "exam-manifest");
  expectValid(requestXml(RegisterReceiptRequest{"E1", archive::Receipt{"clinic-a", "P1", "N", "20260101", "", "x\ny"}}),
              "register-receipt");
  expectValid(requestXml(SetFieldsRequest{"E1", {{"a", "1"}, {"b", ""}}}), "set-fields");
  expectValid(responseXml(ExamListResponse{{exam(), exam()}, 7, 0, 2}), "exams");
  ManifestResponse m;
  m.exam = exam();
  m.series = {SeriesSummary{"1.2.3", "CT", "upper", "maxillary", "complete", 2, 300,
                            HeaderSummary{"ACME", "X", "S", 512, 512, 300, std::array<double, 3>{0.1, 0.1, 0.2}}}};
  m.measurements = {{"overjet", "3.1", "mm", 0, "", ""},
                    {"mesiodistal-width", "10.136", "mm", 16, "maxillary", ""},
                    {"bolton-overall", "", "%", 0, "both", "no mandible teeth"}};
  m.files = {{"teeth/16.stl", 10, std::string(64, 'b')}};
  m.missing = {{"occluded-model", "", "maxillary/marks", "expected one reference mark, found 0"},
               {"arch-stl", "mandible", "mandible/surface", "no plaster surface"}};
  m.exam.attention = "missing occluded-model (maxillary/marks failed: expected one reference mark, found 0)";
  expectValid(responseXml(m), "manifest");
  expectValid(responseXml(ExamUpdatedResponse{ExamUpdatedResponse::FieldsSet, exam()}), "fields-set");
  expectValid(responseXml(ErrorResponse{ErrorCode::NotFound, "no exam E1"}), "error");
  expectValid(examManifestXml(ExamManifest{"E1", {{"overjet", "3.1", "mm", 0, "", ""}}, {{"a.stl", 1, std::string(64, 'c')}}, {{"occluded-model", "", "maxillary/marks", "no mark"}}}),
              "exam-manifest file");
}

}  // namespace
}  // namespace divitor::protocol
