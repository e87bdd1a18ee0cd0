// The real divitor-scp's query endpoint, spoken to with curl as a clinic or the lab would.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "core/archive/api_key.h"
#include "core/archive/sha256.h"
#include "core/protocol/request_xml.h"
#include "core/protocol/response_xml.h"
#include "tests/query/live_archive.h"

namespace divitor::testing {
namespace {

using protocol::ErrorCode;

protocol::Response parsed(const CurlResult& r) { return protocol::parseResponse(r.body, "response"); }

ErrorCode errorCodeOf(const CurlResult& r) {
  const protocol::Response response = parsed(r);
  EXPECT_TRUE(std::holds_alternative<protocol::ErrorResponse>(response)) << r.body;
  return std::get<protocol::ErrorResponse>(response).code;
}

class QueryEndpoint : public ::testing::Test {
 protected:
  LiveArchive live;
  std::string keyA, keyB, keyLab;

  void SetUp() override {
    keyA = live.addKey("clinic-a");
    keyB = live.addKey("clinic-b");
    keyLab = live.addKey("lab", true);
    indexExam(live.index(), "A1", "clinic-a", "PA1", "20261201");
    indexExam(live.index(), "A2", "clinic-a", "PA2", "20261202", archive::ExamState::Rendering);
    indexExam(live.index(), "B1", "clinic-b", "PB1", "20261203");
    indexExam(live.index(), "N1", std::nullopt, "PN1", "20261204", archive::ExamState::Receiving);
    writeExamFolder(live.examsDir(), "A1", {{"maxillary.stl", std::string(100000, 'u')}, {"teeth/16.stl", "tooth 16"}},
                    {{"overjet", "3.1", "mm", 0, "", ""}});
    writeExamFolder(live.examsDir(), "B1", {{"maxillary.stl", "clinic b's model"}});
    live.start();
  }
};

TEST_F(QueryEndpoint, RoundTripOfEveryRequestWithCurl) {
  // Lab: a receipt before the scan, then supplementary fields.
  protocol::RegisterReceiptRequest receipt{"R1", archive::Receipt{"clinic-a", "PR1", "Doe^Jane", "20261210", "20261220",
                                                                  "cracked\nbase"}};
  CurlResult r = live.post(keyLab, protocol::requestXml(receipt));
  ASSERT_EQ(r.status, 200) << r.body;
  auto updated = std::get<protocol::ExamUpdatedResponse>(parsed(r));
  EXPECT_EQ(updated.action, protocol::ExamUpdatedResponse::ReceiptRegistered);
  EXPECT_EQ(updated.exam.code, "R1");
  EXPECT_EQ(updated.exam.state, archive::ExamState::Registered);
  EXPECT_EQ(updated.exam.receipt->notes, "cracked\nbase");

  r = live.post(keyLab, protocol::requestXml(protocol::SetFieldsRequest{"R1", {{"colour", "blue"}, {"box", "12"}}}));
  ASSERT_EQ(r.status, 200) << r.body;
  updated = std::get<protocol::ExamUpdatedResponse>(parsed(r));
  EXPECT_EQ(updated.action, protocol::ExamUpdatedResponse::FieldsSet);
  EXPECT_EQ(updated.exam.supplementary, (std::map<std::string, std::string>{{"box", "12"}, {"colour", "blue"}}));

  // Clinic A: its exams, newest first, paged.
  protocol::QueryExamsRequest q;
  q.limit = 2;
  r = live.post(keyA, protocol::requestXml(q));
  ASSERT_EQ(r.status, 200) << r.body;
  auto list = std::get<protocol::ExamListResponse>(parsed(r));
  EXPECT_EQ(list.total, 3);
  ASSERT_EQ(list.exams.size(), 2u);
  EXPECT_EQ(list.exams[0].code, "A2");
  EXPECT_EQ(list.exams[1].code, "A1");
  q.offset = 2;
  list = std::get<protocol::ExamListResponse>(parsed(live.post(keyA, protocol::requestXml(q))));
  ASSERT_EQ(list.exams.size(), 1u);
  EXPECT_EQ(list.exams[0].code, "R1");  // no study date yet: after the dated ones
  protocol::QueryExamsRequest filtered;
  filtered.patientId = "PA1";
  filtered.state = archive::ExamState::Finished;
  filtered.dateFrom = "20261201";
  filtered.dateTo = "20261201";
  list = std::get<protocol::ExamListResponse>(parsed(live.post(keyA, protocol::requestXml(filtered))));
  ASSERT_EQ(list.exams.size(), 1u);
  EXPECT_EQ(list.exams[0].code, "A1");

  // The manifest, then every file it lists, checked against its SHA-256.
  r = live.post(keyA, protocol::requestXml(protocol::ExamManifestRequest{"A1"}));
  ASSERT_EQ(r.status, 200) << r.body;
  const auto manifest = std::get<protocol::ManifestResponse>(parsed(r));
  ASSERT_EQ(manifest.files.size(), 2u);
  ASSERT_EQ(manifest.measurements.size(), 1u);
  for (const protocol::Artifact& a : manifest.files) {
    const CurlResult file = live.get(keyA, "/v1/exams/A1/files/" + a.name);
    ASSERT_EQ(file.status, 200) << a.name;
    EXPECT_EQ(static_cast<std::int64_t>(file.body.size()), a.size);
    EXPECT_EQ(archive::sha256Hex(file.body), a.sha256);
  }
  // A range: the last 1000 bytes.
  const CurlResult tail = live.get(keyA, "/v1/exams/A1/files/maxillary.stl", {"-H", "Range: bytes=99000-"});
  EXPECT_EQ(tail.status, 206);
  EXPECT_EQ(tail.body.size(), 1000u);
  EXPECT_NE(tail.headers.find("Content-Range: bytes 99000-99999/100000"), std::string::npos) << tail.headers;
  const CurlResult beyond = live.get(keyA, "/v1/exams/A1/files/maxillary.stl", {"-H", "Range: bytes=100000-"});
  EXPECT_EQ(beyond.status, 416);
  EXPECT_NE(beyond.headers.find("Content-Range: bytes */100000"), std::string::npos) << beyond.headers;
  EXPECT_EQ(errorCodeOf(beyond), ErrorCode::RangeNotSatisfiable);
}

TEST_F(QueryEndpoint, ClinicACannotSeeOrDownloadClinicBsExam) {
  protocol::QueryExamsRequest byCode;
  byCode.code = "B1";
  EXPECT_EQ(std::get<protocol::ExamListResponse>(parsed(live.post(keyA, protocol::requestXml(byCode)))).total, 0);
  protocol::QueryExamsRequest byClinic;
  byClinic.clinic = "clinic-b";
  EXPECT_EQ(std::get<protocol::ExamListResponse>(parsed(live.post(keyA, protocol::requestXml(byClinic)))).total, 0);
  protocol::QueryExamsRequest byPatient;
  byPatient.patientId = "PB1";
  EXPECT_EQ(std::get<protocol::ExamListResponse>(parsed(live.post(keyA, protocol::requestXml(byPatient)))).total, 0);
  // The exam without a receipt belongs to nobody: only the lab sees it.
  protocol::QueryExamsRequest all;
  const auto asA = std::get<protocol::ExamListResponse>(parsed(live.post(keyA, protocol::requestXml(all))));
  for (const auto& e : asA.exams) EXPECT_EQ(e.clinic, "clinic-a") << e.code;
  EXPECT_EQ(std::get<protocol::ExamListResponse>(parsed(live.post(keyLab, protocol::requestXml(all)))).total, 4);

  // 404, with the same answer as for an exam that does not exist.
  const CurlResult other = live.post(keyA, protocol::requestXml(protocol::ExamManifestRequest{"B1"}));
  const CurlResult none = live.post(keyA, protocol::requestXml(protocol::ExamManifestRequest{"B9"}));
  EXPECT_EQ(other.status, 404);
  EXPECT_EQ(errorCodeOf(other), ErrorCode::NotFound);
  EXPECT_EQ(std::get<protocol::ErrorResponse>(parsed(other)).message, "no exam B1");
  EXPECT_EQ(none.status, 404);
  EXPECT_EQ(live.post(keyA, protocol::requestXml(protocol::ExamManifestRequest{"N1"})).status, 404);

  // Guessing artifact URLs.
  const CurlResult guessed = live.get(keyA, "/v1/exams/B1/files/maxillary.stl");
  const CurlResult missing = live.get(keyA, "/v1/exams/B9/files/maxillary.stl");
  EXPECT_EQ(guessed.status, 404);
  EXPECT_EQ(guessed.body, missing.body);
  EXPECT_EQ(guessed.body.find("clinic b"), std::string::npos);
  EXPECT_EQ(live.get(keyB, "/v1/exams/B1/files/maxillary.stl").body, "clinic b's model");
  // A clinic key cannot do lab calls.
  const CurlResult forbidden = live.post(
      keyA, protocol::requestXml(protocol::RegisterReceiptRequest{"B1", archive::Receipt{"clinic-a", "", "", "", "", ""}}));
  EXPECT_EQ(forbidden.status, 403);
  EXPECT_EQ(live.index().findExam("B1")->clinic, "clinic-b");

  const std::string log = readFile(live.log());
  EXPECT_NE(log.find("denied POST /v1/xml"), std::string::npos) << log;
  EXPECT_NE(log.find("asked for file maxillary.stl of exam B1"), std::string::npos) << log;
  EXPECT_EQ(log.find("Name^PB1"), std::string::npos);  // no patient names in the log
}

TEST_F(QueryEndpoint, WrongMissingOrRevokedKeyIs401) {
  const std::string xml = protocol::requestXml(protocol::QueryExamsRequest{});
  for (const std::vector<std::string>& headers : std::vector<std::vector<std::string>>{
           {}, {"-H", "Authorization: Bearer " + std::string(64, 'f')}, {"-H", "Authorization: Basic YTpi"},
           {"-H", "Authorization: Bearer " + archive::apiKeyHash(keyA)}, {"-H", "Authorization: Bearer"}}) {
    const CurlResult r = live.post("", xml, headers);
    EXPECT_EQ(r.status, 401) << (headers.empty() ? "no key" : headers[1]);
    EXPECT_EQ(errorCodeOf(r), ErrorCode::Unauthorized);
    EXPECT_NE(r.headers.find("WWW-Authenticate: Bearer"), std::string::npos);
  }
  EXPECT_EQ(live.get("", "/v1/exams/A1/files/maxillary.stl").status, 401);
  EXPECT_EQ(live.get(std::string(64, '0'), "/v1/exams/A1/files/maxillary.stl").status, 401);

  EXPECT_EQ(live.post(keyA, xml).status, 200);
  const RunResult revoke =
      run({binaryPath("divitor").string(), "clinic", "revoke", "clinic-a", "--config", live.config().string()});
  ASSERT_EQ(revoke.exitCode, 0) << revoke.err;
  EXPECT_EQ(live.post(keyA, xml).status, 401);
  EXPECT_EQ(live.get(keyA, "/v1/exams/A1/files/maxillary.stl").status, 401);
  // A new key for the clinic works; the old one stays dead.
  const std::string again = live.addKey("clinic-a");
  EXPECT_EQ(live.post(again, xml).status, 200);
  EXPECT_EQ(live.post(keyA, xml).status, 401);
  // Logged once per burst with a count, not a line per attempt.
  const auto logged = [&] { return readFile(live.log()).find("missing or wrong API key") != std::string::npos; };
  for (int i = 0; i < 100 && !logged(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(logged()) << readFile(live.log());
  EXPECT_EQ(readFile(live.log()).find("unknown or revoked API key"), std::string::npos);
}

TEST_F(QueryEndpoint, MalformedXmlAndEntityExpansionAre400WithAnXmlError) {
  struct Case {
    std::string xml, expected;
  };
  const std::vector<Case> cases = {
      {"<divitor-request version=\"1\"><query-exams", "malformed XML"},
      {"<?xml version=\"1.0\"?>\n<!DOCTYPE lolz [<!ENTITY lol \"lol\"><!ENTITY lol2 \"&lol;&lol;&lol;\">]>\n"
       "<divitor-request version=\"1\"><query-exams patient-name=\"&lol2;\"/></divitor-request>",
       "DTD"},
      {"<!DOCTYPE x SYSTEM \"file:///etc/passwd\"><divitor-request version=\"1\"/>", "DTD"},
      {"<divitor-request version=\"1\">\n<exam-manifest exam=\"../../etc\"/>\n</divitor-request>", "request:2"},
      {"<divitor-request version=\"1\"><query-exams sql=\"' OR 1=1 --\"/></divitor-request>", "unknown attribute"},
      {"", "empty document"},
  };
  for (const Case& c : cases) {
    const CurlResult r = live.post(keyA, c.xml);
    EXPECT_EQ(r.status, 400) << c.xml;
    const protocol::Response response = parsed(r);
    const auto& e = std::get<protocol::ErrorResponse>(response);
    EXPECT_EQ(e.code, ErrorCode::BadRequest);
    EXPECT_NE(e.message.find(c.expected), std::string::npos) << e.message;
  }
  std::string deep = "<divitor-request version=\"1\">";
  for (int i = 0; i < 3000; ++i) deep += "<a>";
  for (int i = 0; i < 3000; ++i) deep += "</a>";
  EXPECT_EQ(live.post(keyA, deep + "</divitor-request>").status, 400);
  const CurlResult v2 = live.post(keyA, "<divitor-request version=\"2\"><query-exams/></divitor-request>");
  EXPECT_EQ(v2.status, 400);
  EXPECT_EQ(errorCodeOf(v2), ErrorCode::UnsupportedVersion);
  // The server is still there and well.
  EXPECT_EQ(live.post(keyA, protocol::requestXml(protocol::QueryExamsRequest{})).status, 200);
}

TEST_F(QueryEndpoint, HugeBodyIs413AndTooManyOrTooLargeHeadersAre431) {
  const std::string huge = "<divitor-request version=\"1\"><query-exams patient-name=\"" + std::string(200000, 'x') +
                           "\"/></divitor-request>";
  const CurlResult big = live.post(keyA, huge);
  EXPECT_EQ(big.status, 413);
  EXPECT_EQ(errorCodeOf(big), ErrorCode::TooLarge);
  // Chunked, without a Content-Length: cut at the limit while reading.
  const CurlResult chunked = live.post(keyA, huge, {"-H", "Transfer-Encoding: chunked"});
  EXPECT_EQ(chunked.status, 413);

  std::vector<std::string> many;
  for (int i = 0; i < 40; ++i) many.insert(many.end(), {"-H", "X-Filler-" + std::to_string(i) + ": 1"});
  const CurlResult headers = live.post(keyA, protocol::requestXml(protocol::QueryExamsRequest{}), many);
  EXPECT_EQ(headers.status, 431);
  EXPECT_EQ(errorCodeOf(headers), ErrorCode::HeadersTooLarge);
  const CurlResult longHeader =
      live.post(keyA, protocol::requestXml(protocol::QueryExamsRequest{}), {"-H", "X-Long: " + std::string(9000, 'h')});
  EXPECT_EQ(longHeader.status, 431);
  EXPECT_EQ(live.post(keyA, protocol::requestXml(protocol::QueryExamsRequest{})).status, 200);
}

TEST_F(QueryEndpoint, PathTraversalAndBadExamCodesAreNotFound) {
  for (const char* path :
       {"/v1/exams/A1/files/..%2f..%2findex.sqlite", "/v1/exams/A1/files/../../index.sqlite",
        "/v1/exams/..%2fB1/files/maxillary.stl", "/v1/exams/A1/files/%2e%2e/B1/maxillary.stl",
        "/v1/exams/A1/files/manifest.xml", "/v1/exams/A1/files//etc/passwd", "/v1/exams/A1/files/teeth%2f16.stl",
        "/v1/exams/A1%00/files/maxillary.stl", "/v1/exams/-A1/files/maxillary.stl", "/v1/exams/A1/files/",
        "/v1/exams/A1/files/.hidden", "/etc/passwd", "/v1/exams/A1"}) {
    const CurlResult r = live.get(keyA, path, {"--path-as-is"});
    EXPECT_EQ(r.status, 404) << path;
    EXPECT_EQ(errorCodeOf(r), ErrorCode::NotFound) << path;
  }
  EXPECT_EQ(live.get(keyA, "/v1/exams/A1/files/teeth/16.stl").body, "tooth 16");
  const CurlResult badCode =
      live.post(keyA, "<divitor-request version=\"1\"><exam-manifest exam=\"A1/../B1\"/></divitor-request>");
  EXPECT_EQ(badCode.status, 400);
  EXPECT_EQ(live.get(keyA, "/v1/xml").status, 405);
  EXPECT_NE(readFile(live.log()).find("invalid artifact path"), std::string::npos);
}

// Connects, sends part of a request, then nothing: the server must hang up by itself.
TEST_F(QueryEndpoint, SlowClientIsCutOff) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in at{};
  at.sin_family = AF_INET;
  at.sin_port = htons(static_cast<std::uint16_t>(live.port()));
  at.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&at), sizeof at), 0);
  const std::string partial = "POST /v1/xml HTTP/1.1\r\nHost: x\r\nContent-Length: 100\r\n";
  ASSERT_EQ(::send(fd, partial.data(), partial.size(), 0), static_cast<ssize_t>(partial.size()));
  const auto start = std::chrono::steady_clock::now();
  pollfd p{fd, POLLIN, 0};
  bool closed = false;
  // The client keeps sending, so only a deadline on the whole request closes the
  // connection within the window; its length leaves room for a loaded machine (the
  // request-timeout is 2 s: an upper bound near it failed under a parallel ctest).
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(10)) {
    if (::poll(&p, 1, 200) > 0) {
      char buffer[512];
      if (::recv(fd, buffer, sizeof buffer, 0) <= 0) {
        closed = true;
        break;
      }
    }
    // Trickle one byte a second: a deadline per read would never fire.
    if (::send(fd, "X", 1, MSG_NOSIGNAL) < 0) {
      closed = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
  }
  ::close(fd);
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_TRUE(closed);
  EXPECT_GE(took, std::chrono::milliseconds(1500));
  // The timer closes the socket before its handler logs why: the line may follow the close.
  const auto logged = [&] { return readFile(live.log()).find("timed out") != std::string::npos; };
  for (int i = 0; i < 50 && !logged(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(logged()) << readFile(live.log());
  EXPECT_EQ(live.post(keyA, protocol::requestXml(protocol::QueryExamsRequest{})).status, 200);
}

}  // namespace
}  // namespace divitor::testing
