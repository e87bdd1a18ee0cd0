// The viewer's routes of the real divitor-scp, with curl: the static files and their
// headers, the exam's ZIP (whole, ranges, HEAD, 304, other clinics), gzip and ETags of files.
#include <gtest/gtest.h>

#include "core/archive/sha256.h"
#include "tests/query/live_archive.h"

namespace divitor::testing {
namespace {

std::string header(const CurlResult& r, const std::string& name) {
  std::string lower = r.headers;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::string key = name;
  for (char& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const auto at = lower.find("\n" + key + ": ");
  if (at == std::string::npos) return {};
  const auto start = at + key.size() + 3;
  return r.headers.substr(start, r.headers.find('\r', start) - start);
}

class ViewerRoutes : public ::testing::Test {
 protected:
  TempDir web{"divitor-web"};
  std::unique_ptr<LiveArchive> live;
  std::string keyA, keyB;
  const std::string model = std::string(200000, 'm') + "end";

  void SetUp() override {
    writeFile(web / "index.html", "<!doctype html><title>viewer</title>");
    std::filesystem::create_directories(web / "app");
    writeFile(web / "app" / "viewer.js", "console.log('viewer');");
    writeFile(web / "secret.txt", "not served");
    live = std::make_unique<LiveArchive>("web=\"" + web.path().string() + "\"");
    keyA = live->addKey("clinic-a");
    keyB = live->addKey("clinic-b");
    indexExam(live->index(), "A1", "clinic-a", "PA1", "20261201");
    writeExamFolder(live->examsDir(), "A1", {{"maxillary.ply", model}, {"teeth/teeth.xml", "<teeth/>"}, {"empty.csv", ""}});
    live->start();
  }
};

TEST_F(ViewerRoutes, PageAndAppFilesComeWithTheSecurityHeadersAndNothingElseIsServed) {
  const CurlResult page = live->get("", "/");
  ASSERT_EQ(page.status, 200) << page.err;
  EXPECT_EQ(page.body, "<!doctype html><title>viewer</title>");
  EXPECT_EQ(header(page, "Content-Type"), "text/html; charset=utf-8");
  EXPECT_NE(header(page, "Content-Security-Policy").find("script-src 'self'"), std::string::npos);
  EXPECT_NE(header(page, "Content-Security-Policy").find("frame-ancestors 'none'"), std::string::npos);
  EXPECT_EQ(header(page, "Content-Security-Policy").find("unsafe-inline"), std::string::npos);
  EXPECT_EQ(header(page, "X-Content-Type-Options"), "nosniff");
  EXPECT_EQ(header(page, "Referrer-Policy"), "no-referrer");
  const CurlResult js = live->get("", "/app/viewer.js");
  EXPECT_EQ(js.status, 200);
  EXPECT_EQ(header(js, "Content-Type"), "text/javascript; charset=utf-8");
  // The API's answers carry the same headers.
  EXPECT_EQ(header(live->post("", "<divitor-request version=\"1\"><query-exams/></divitor-request>"), "X-Content-Type-Options"),
            "nosniff");
  for (const char* path : {"/secret.txt", "/app/../secret.txt", "/app/%2e%2e/secret.txt", "/app/", "/app/.hidden",
                                 "/app/viewer.js/x", "/index.htm"}) {
    const CurlResult r = live->get("", path, {"--path-as-is"});  // curl would fold the dots
    EXPECT_EQ(r.status, 404) << path;
    EXPECT_EQ(r.body.find("not served"), std::string::npos) << path;
  }
  EXPECT_EQ(live->curl("/", {"-X", "POST", "-d", "x"}).status, 405);
  // Rebuilt while the daemon runs: the new bytes, whole, with a new ETag.
  writeFile(web / "app" / "viewer.js", "console.log('viewer, rebuilt and longer');");
  const CurlResult again = live->get("", "/app/viewer.js");
  EXPECT_EQ(again.body, "console.log('viewer, rebuilt and longer');");
  EXPECT_NE(header(again, "ETag"), header(js, "ETag"));
}

TEST_F(ViewerRoutes, ExamZipIsExactWholeRangedAndOnlyForItsClinic) {
  const std::filesystem::path zip = live->dir() / "a1.zip";
  const CurlResult whole = live->get(keyA, "/v1/exams/A1/zip");
  ASSERT_EQ(whole.status, 200) << whole.body;
  EXPECT_EQ(header(whole, "Content-Type"), "application/zip");
  EXPECT_EQ(header(whole, "Content-Length"), std::to_string(whole.body.size()));
  EXPECT_EQ(header(whole, "Content-Disposition"), "attachment; filename=\"A1.zip\"");
  writeFile(zip, whole.body);
  // Python's zipfile reads it back: names under A1/, the bytes, the CRCs.
  const RunResult check = run({"/usr/bin/python3", "-c",
                               "import sys, zipfile\n"
                               "z = zipfile.ZipFile(sys.argv[1])\n"
                               "assert z.testzip() is None\n"
                               "print(' '.join(sorted(z.namelist())))\n"
                               "print(len(z.read('A1/maxillary.ply')))\n",
                               zip.string()});
  EXPECT_EQ(check.exitCode, 0) << check.err;
  EXPECT_EQ(check.out, "A1/empty.csv A1/maxillary.ply A1/teeth/teeth.xml\n" + std::to_string(model.size()) + "\n");
  EXPECT_EQ(run({"unzip", "-tq", zip.string()}).exitCode, 0);

  // A resumed download: two ranges make the same archive; a range past the end is 416.
  const std::size_t cut = 100001;
  const CurlResult first = live->get(keyA, "/v1/exams/A1/zip", {"-H", "Range: bytes=0-" + std::to_string(cut - 1)});
  const CurlResult rest = live->get(keyA, "/v1/exams/A1/zip", {"-H", "Range: bytes=" + std::to_string(cut) + "-"});
  EXPECT_EQ(first.status, 206);
  EXPECT_EQ(rest.status, 206);
  EXPECT_EQ(header(rest, "Content-Range"),
            "bytes " + std::to_string(cut) + "-" + std::to_string(whole.body.size() - 1) + "/" + std::to_string(whole.body.size()));
  EXPECT_EQ(first.body + rest.body, whole.body);
  const CurlResult beyond = live->get(keyA, "/v1/exams/A1/zip", {"-H", "Range: bytes=" + std::to_string(whole.body.size()) + "-"});
  EXPECT_EQ(beyond.status, 416);
  EXPECT_EQ(header(beyond, "Content-Range"), "bytes */" + std::to_string(whole.body.size()));

  // HEAD: the length without the body; If-None-Match with the ETag: 304.
  const CurlResult head = live->get(keyA, "/v1/exams/A1/zip", {"-I"});
  EXPECT_EQ(head.status, 200);
  EXPECT_EQ(header(head, "Content-Length"), std::to_string(whole.body.size()));
  const CurlResult cached = live->get(keyA, "/v1/exams/A1/zip", {"-H", "If-None-Match: " + header(whole, "ETag")});
  EXPECT_EQ(cached.status, 304);
  EXPECT_TRUE(cached.body.empty());

  // Another clinic, no key, an unknown exam, a bad code, a POST: refused, nothing revealed.
  EXPECT_EQ(live->get(keyB, "/v1/exams/A1/zip").status, 404);
  EXPECT_EQ(live->get("", "/v1/exams/A1/zip").status, 401);
  EXPECT_EQ(live->get(keyA, "/v1/exams/NOPE/zip").status, 404);
  EXPECT_EQ(live->get(keyA, "/v1/exams/..%2fA1/zip", {"--path-as-is"}).status, 404);
  EXPECT_EQ(live->get(keyA, "/v1/exams/A1/zip/more").status, 404);
  EXPECT_EQ(live->curl("/v1/exams/A1/zip", {"-X", "POST", "-H", "Authorization: Bearer " + keyA}).status, 405);
  const std::string log = readFile(live->log());
  EXPECT_NE(log.find("asked for the files of exam A1"), std::string::npos) << log;
}

TEST_F(ViewerRoutes, FilesComeGzipEncodedWhenAcceptedAndAre304ForTheirSha256) {
  const std::string sha = archive::sha256Hex(model);
  const CurlResult gz = live->get(keyA, "/v1/exams/A1/files/maxillary.ply", {"-H", "Accept-Encoding: gzip"});
  ASSERT_EQ(gz.status, 200);
  EXPECT_EQ(header(gz, "Content-Encoding"), "gzip");
  EXPECT_LT(gz.body.size(), model.size() / 20);
  EXPECT_EQ(header(gz, "ETag"), "\"" + sha + ".gz\"");
  const CurlResult decoded = live->get(keyA, "/v1/exams/A1/files/maxillary.ply", {"--compressed"});
  EXPECT_EQ(decoded.body, model);
  // gzip;q=0 refuses it; a range is always of the stored bytes.
  EXPECT_EQ(header(live->get(keyA, "/v1/exams/A1/files/maxillary.ply", {"-H", "Accept-Encoding: gzip;q=0"}), "Content-Encoding"), "");
  const CurlResult part = live->get(keyA, "/v1/exams/A1/files/maxillary.ply", {"-H", "Accept-Encoding: gzip", "-H", "Range: bytes=200000-"});
  EXPECT_EQ(part.status, 206);
  EXPECT_EQ(part.body, "end");
  for (const std::string& tag : {"\"" + sha + "\"", "\"" + sha + ".gz\"", "W/\"" + sha + "\"", "\"other\", \"" + sha + "\""}) {
    const CurlResult cached = live->get(keyA, "/v1/exams/A1/files/maxillary.ply", {"-H", "If-None-Match: " + tag});
    EXPECT_EQ(cached.status, 304) << tag;
    EXPECT_TRUE(cached.body.empty());
  }
  EXPECT_EQ(live->get(keyA, "/v1/exams/A1/files/maxillary.ply", {"-H", "If-None-Match: \"" + std::string(64, '0') + "\""}).status, 200);
  // Another clinic's key gets 404 with or without a matching ETag (no existence oracle).
  EXPECT_EQ(live->get(keyB, "/v1/exams/A1/files/maxillary.ply", {"-H", "If-None-Match: \"" + sha + "\""}).status, 404);
}

}  // namespace
}  // namespace divitor::testing
