#include <gtest/gtest.h>

#include "core/error/error.h"
#include "core/protocol/request_xml.h"
#include "core/protocol/response_xml.h"

namespace divitor::protocol {
namespace {

archive::ExamRecord sampleExam() {
  archive::ExamRecord e;
  e.code = "E2026-0042";
  e.accessionNumber = "ACC42";
  e.patientId = "P-17";
  e.patientName = "Dupont^Anne <\"&'>";
  e.studyDate = "20261201";
  e.studyUid = "1.2.3.4";
  e.state = archive::ExamState::Finished;
  e.clinic = "clinic-a";
  e.receipt = archive::Receipt{"clinic-a", "P-17", "Dupont^Anne", "20261130", "20261215", "two lines\nof notes\twith tab"};
  e.receiptAt = 1765000000123;
  e.supplementary = {{"colour", "blue"}, {"priority", "high"}};
  e.createdAt = 1764000000000;
  e.updatedAt = 1765000000999;
  return e;
}

TEST(ProtocolMessages, EveryRequestRoundTrips) {
  QueryExamsRequest q;
  q.code = "E1";
  q.patientId = "P 1";
  q.patientName = "dup%_";
  q.dateFrom = "20260101";
  q.dateTo = "20261231";
  q.state = archive::ExamState::Finished;
  q.clinic = "clinic-a";
  q.offset = 40;
  q.limit = 20;
  RegisterReceiptRequest r{"E2", archive::Receipt{"clinic-b", "P2", "Name^Two", "20260105", "20260110", "a\nb"}};
  SetFieldsRequest s{"E3", {{"colour", "red"}, {"remove-me", ""}}};
  for (const Request& request : {Request{q}, Request{QueryExamsRequest{}}, Request{ExamManifestRequest{"E9.x_y-z"}},
                                 Request{r}, Request{s}}) {
    const std::string xml = requestXml(request);
    EXPECT_EQ(parseRequest(xml, "request"), request) << xml;
  }
}

TEST(ProtocolMessages, EveryResponseRoundTrips) {
  ExamListResponse list{{sampleExam(), archive::ExamRecord{}}, 2, 0, 100};
  list.exams[1].code = "E2";  // no clinic, receipt, fields or optional text
  ManifestResponse manifest;
  manifest.exam = sampleExam();
  SeriesSummary s1{"1.2.3", "CT", "maxilla", "maxillary", "complete", 1, 320,
                   HeaderSummary{"ACME", "Scan 3", "ST1", 512, 512, 320, std::array<double, 3>{0.1, 0.1, 0.125}}};
  SeriesSummary s2{"1.2.4", "CT", "", "", "receiving", std::nullopt, 7, std::nullopt};
  manifest.series = {s1, s2};
  manifest.measurements = {{"intermolar-width-upper", "45.20", "mm", 0, "", ""},
                           {"overjet", "3.1", "", 0, "", ""},
                           {"crown-height", "", "mm", 36, "mandible", "no cervical cut"}};
  manifest.files = {{"maxillary.stl", 1234, std::string(64, 'a')}, {"teeth/16.stl", 0, std::string(64, '0')}};
  manifest.missing = {{"occluded-model", "", "maxillary/marks", "found 0 marks"}};
  manifest.exam.attention = "missing occluded-model (maxillary/marks failed: found 0 marks)";
  for (const Response& response :
       {Response{list}, Response{ExamListResponse{}}, Response{manifest},
        Response{ExamUpdatedResponse{ExamUpdatedResponse::ReceiptRegistered, sampleExam()}},
        Response{ExamUpdatedResponse{ExamUpdatedResponse::FieldsSet, sampleExam()}},
        Response{ErrorResponse{ErrorCode::NotFound, "no exam E7"}},
        Response{ErrorResponse{ErrorCode::HeadersTooLarge, ""}}}) {
    const std::string xml = responseXml(response);
    EXPECT_EQ(parseResponse(xml, "response"), response) << xml;
  }
}

TEST(ProtocolMessages, ErrorCodesHaveNamesAndStatuses) {
  EXPECT_EQ(httpStatus(ErrorCode::Unauthorized), 401);
  EXPECT_EQ(httpStatus(ErrorCode::NotFound), 404);
  EXPECT_EQ(httpStatus(ErrorCode::TooLarge), 413);
  EXPECT_EQ(httpStatus(ErrorCode::RangeNotSatisfiable), 416);
  EXPECT_EQ(httpStatus(ErrorCode::HeadersTooLarge), 431);
  for (ErrorCode c : {ErrorCode::BadRequest, ErrorCode::UnsupportedVersion, ErrorCode::Forbidden, ErrorCode::Timeout,
                      ErrorCode::Internal})
    EXPECT_EQ(errorCodeFromName(errorCodeName(c)), c);
  EXPECT_FALSE(errorCodeFromName("nope"));
}

TEST(ProtocolMessages, ValidatorsOfValues) {
  EXPECT_TRUE(isValidDate("20240229"));
  EXPECT_FALSE(isValidDate("20230229"));
  EXPECT_FALSE(isValidDate("2023-01-01"));
  EXPECT_FALSE(isValidDate("20231301"));
  EXPECT_TRUE(isValidClinicName("clinic_A-1.2"));
  EXPECT_FALSE(isValidClinicName("-clinic"));
  EXPECT_FALSE(isValidClinicName("a b"));
  EXPECT_FALSE(isValidClinicName(std::string(65, 'a')));
  EXPECT_FALSE(isValidFieldName(""));
}

// Every hostile or malformed request is BadInput naming the source and line.
struct HostileRequest {
  const char* name;
  std::string xml;
  const char* expected;  // a piece of the message
};

std::string wrap(const std::string& body) { return "<divitor-request version=\"1\">\n" + body + "\n</divitor-request>"; }

TEST(ProtocolMessages, HostileRequestsAreBadInputWithTheLine) {
  std::string deep = "<divitor-request version=\"1\">";
  for (int i = 0; i < 5000; ++i) deep += "<set-fields>";
  for (int i = 0; i < 5000; ++i) deep += "</set-fields>";
  deep += "</divitor-request>";
  const std::vector<HostileRequest> cases = {
      {"empty", "", "empty document"},
      {"truncated", "<divitor-request version=\"1\"><query-exams", "request:1"},
      {"not xml", "GET / HTTP/1.1", "malformed XML"},
      {"doctype", "<!DOCTYPE divitor-request [<!ENTITY a \"aaaa\">]>\n" + wrap("<query-exams code=\"&a;\"/>"), "DTD"},
      {"billion laughs",
       "<?xml version=\"1.0\"?>\n<!DOCTYPE lolz [<!ENTITY lol \"lol\"><!ENTITY lol2 \"&lol;&lol;&lol;&lol;\">]>\n" +
           wrap("<query-exams patient-name=\"&lol2;\"/>"),
       "DTD"},
      {"external entity", "<!DOCTYPE x SYSTEM \"file:///etc/passwd\">" + wrap("<query-exams/>"), "DTD"},
      {"deep nesting", deep, "nested deeper"},
      {"oversized", wrap("<query-exams patient-name=\"" + std::string(2 << 20, 'a') + "\"/>"), "larger than"},
      {"wrong root", "<request version=\"1\"><query-exams/></request>", "expected <divitor-request>"},
      {"no version", "<divitor-request><query-exams/></divitor-request>", "version"},
      {"no request", wrap(""), "no request element"},
      {"two requests", wrap("<query-exams/>\n<query-exams/>"), "request:3"},
      {"unknown request", wrap("<drop-table/>"), "unknown element"},
      {"unknown attribute", wrap("<query-exams sql=\"1; DROP TABLE exams\"/>"), "unknown attribute"},
      {"traversal exam code", wrap("<exam-manifest exam=\"../../etc\"/>"), "not a valid exam code"},
      {"bad date", wrap("<query-exams date-from=\"20230230\"/>"), "date-from"},
      {"dates reversed", wrap("<query-exams date-from=\"20240101\" date-to=\"20230101\"/>"), "before date-from"},
      {"bad state", wrap("<query-exams state=\"deleted\"/>"), "unknown exam state"},
      {"limit zero", wrap("<query-exams limit=\"0\"/>"), "out of range"},
      {"negative offset", wrap("<query-exams offset=\"-1\"/>"), "out of range"},
      {"limit not a number", wrap("<query-exams limit=\"10; --\"/>"), "not an integer"},
      {"text content", wrap("<query-exams>text</query-exams>"), "text content"},
      {"control character", wrap("<query-exams patient-id=\"a&#1;b\"/>"), "request:"},
      {"long patient id", wrap("<query-exams patient-id=\"" + std::string(300, 'p') + "\"/>"), "longer than"},
      {"receipt without clinic", wrap("<register-receipt exam=\"E1\"/>"), "clinic"},
      {"receipt bad clinic", wrap("<register-receipt exam=\"E1\" clinic=\"a/b\"/>"), "clinic name"},
      {"fields empty", wrap("<set-fields exam=\"E1\"/>"), "at least one"},
      {"field twice", wrap("<set-fields exam=\"E1\"><field name=\"a\" value=\"1\"/><field name=\"a\"/></set-fields>"),
       "more than once"},
      {"bad field name", wrap("<set-fields exam=\"E1\"><field name=\"a b\"/></set-fields>"), "field name"},
  };
  for (const HostileRequest& c : cases) {
    try {
      parseRequest(c.xml, "request");
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadInput) << c.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << c.name << ": " << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("request", 0), 0u) << c.name << ": " << e.what();
    }
  }
}

TEST(ProtocolMessages, AnUndeclaredEntityStaysLiteralText) {
  const Request r = parseRequest(wrap("<query-exams patient-name=\"&xxe;\"/>"), "request");
  EXPECT_EQ(std::get<QueryExamsRequest>(r).patientName, "&xxe;");
}

TEST(ProtocolMessages, TooManyFieldsAreRefused) {
  std::string body = "<set-fields exam=\"E1\">";
  for (std::size_t i = 0; i <= kMaxRequestFields; ++i) body += "<field name=\"f" + std::to_string(i) + "\"/>";
  EXPECT_THROW(parseRequest(wrap(body + "</set-fields>"), "request"), Error);
}

TEST(ProtocolMessages, AnotherVersionIsUnsupportedNotBadInput) {
  try {
    parseRequest("<divitor-request version=\"2\"><query-exams/></divitor-request>", "request");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Unsupported);
    EXPECT_NE(std::string(e.what()).find("version 2"), std::string::npos);
  }
}

TEST(ProtocolMessages, MalformedResponsesAreBadInput) {
  for (const std::string& xml :
       {std::string(""), std::string("<html>502 Bad Gateway</html>"),
        std::string("<divitor-response version=\"1\"><exams total=\"x\"/></divitor-response>"),
        std::string("<divitor-response version=\"1\"><manifest/></divitor-response>"),
        std::string("<divitor-response version=\"1\"><error code=\"teapot\"/></divitor-response>"),
        std::string("<divitor-response version=\"1\"><manifest><exam code=\"E1\" state=\"finished\"/>"
                    "<file name=\"../x\" size=\"1\" sha256=\"" + std::string(64, 'a') + "\"/></manifest></divitor-response>")}) {
    EXPECT_THROW(parseResponse(xml, "response"), Error) << xml;
  }
}

}  // namespace
}  // namespace divitor::protocol
