#pragma once
// The real divitor-scp on free loopback ports over a temporary archive, with keys made by
// `divitor clinic add`, exams indexed through the ArchiveIndex API and exam folders written
// as the render daemon publishes them. curl() speaks to it as a clinic would.
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/archive/sqlite_index.h"
#include "tests/protocol/exam_fixture.h"
#include "tests/testing/testing.h"

namespace divitor::testing {

struct CurlResult {
  int status = 0;  // HTTP status; 0 when curl failed
  std::string body, headers, err;
};

class LiveArchive {
 public:
  // extraQuery: more attributes of <query>, e.g. tls-cert="..." tls-key="...".
  explicit LiveArchive(const std::string& extraQuery = "") : queryPort_(freeLoopbackPort()) {
    const int scpPort = freeLoopbackPort();
    writeFile(tmp_ / "divitor.xml",
              "<divitor>\n  <archive root=\"archive\"/>\n  <scp aet=\"DIVITOR\" bind=\"127.0.0.1\" port=\"" +
                  std::to_string(scpPort) +
                  "\"/>\n  <query bind=\"127.0.0.1\" port=\"" + std::to_string(queryPort_) +
                  "\" max-body=\"64KiB\" max-headers=\"32\" max-header-bytes=\"8KiB\" request-timeout=\"2s\""
                  " page-size=\"50\" max-page-size=\"200\" " + extraQuery + "/>\n  <log level=\"info\"/>\n</divitor>\n");
    std::filesystem::create_directories(archiveRoot());
    index_ = std::make_unique<archive::SqliteIndex>(archiveRoot() / "index.sqlite");
  }

  const std::filesystem::path& dir() const { return tmp_.path(); }
  std::filesystem::path config() const { return tmp_ / "divitor.xml"; }
  std::filesystem::path archiveRoot() const { return tmp_ / "archive"; }
  std::filesystem::path examsDir() const { return archiveRoot() / "exams"; }
  std::filesystem::path log() const { return tmp_ / "scp.log"; }
  archive::ArchiveIndex& index() { return *index_; }
  int port() const { return queryPort_; }
  std::string url(bool tls = false) const {
    return std::string(tls ? "https" : "http") + "://127.0.0.1:" + std::to_string(queryPort_);
  }

  void start() {
    server_ = std::make_unique<Process>(std::vector<std::string>{binaryPath("divitor-scp").string(), "--config",
                                                                  config().string()},
                                        std::vector<std::string>{}, log());
    ASSERT_TRUE(waitForPort(queryPort_)) << readFile(log());
  }
  void kill9() {
    server_->kill(9);
    server_.reset();
  }
  void stop() { server_.reset(); }

  // `divitor clinic add [--lab] NAME`: the key it printed.
  std::string addKey(const std::string& name, bool lab = false) {
    std::vector<std::string> argv{binaryPath("divitor").string(), "clinic", "add", name, "--config", config().string()};
    if (lab) argv.push_back("--lab");
    const RunResult r = run(argv, std::chrono::seconds(30));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    std::string key = r.out;
    while (!key.empty() && (key.back() == '\n' || key.back() == '\r')) key.pop_back();
    EXPECT_EQ(key.size(), 64u) << r.out;
    return key;
  }

  // curl with these extra arguments against path; the status and body.
  CurlResult curl(const std::string& path, const std::vector<std::string>& extra, bool tls = false) {
    const std::filesystem::path body = tmp_ / "curl.body", headers = tmp_ / "curl.headers";
    std::filesystem::remove(body);
    std::filesystem::remove(headers);
    std::vector<std::string> argv{"curl", "-sS", "--max-time", "20", "-o", body.string(), "-D", headers.string(),
                                  "-w", "%{http_code}"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    argv.push_back(url(tls) + path);
    const RunResult r = run(argv, std::chrono::seconds(30));
    CurlResult out;
    out.status = std::atoi(r.out.c_str());
    out.err = r.err;
    if (std::filesystem::exists(body)) out.body = readFile(body);
    if (std::filesystem::exists(headers)) out.headers = readFile(headers);
    return out;
  }

  // POST one XML request to /v1/xml with this key (empty: no Authorization header).
  CurlResult post(const std::string& key, const std::string& xml, std::vector<std::string> extra = {}) {
    writeFile(tmp_ / "request.xml", xml);
    std::vector<std::string> args{"-X", "POST", "-H", "Content-Type: application/xml", "--data-binary",
                                  "@" + (tmp_ / "request.xml").string()};
    if (!key.empty()) args.insert(args.end(), {"-H", "Authorization: Bearer " + key});
    args.insert(args.end(), extra.begin(), extra.end());
    return curl("/v1/xml", args);
  }

  CurlResult get(const std::string& key, const std::string& path, std::vector<std::string> extra = {}) {
    if (!key.empty()) extra.insert(extra.end(), {"-H", "Authorization: Bearer " + key});
    return curl(path, extra);
  }

 private:
  TempDir tmp_{"divitor-query"};
  int queryPort_;
  std::unique_ptr<archive::SqliteIndex> index_;
  std::unique_ptr<Process> server_;
};

}  // namespace divitor::testing
