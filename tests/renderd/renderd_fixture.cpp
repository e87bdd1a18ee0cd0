#include "tests/renderd/renderd_fixture.h"

#include <mutex>

#include "core/archive/open_index.h"
#include "core/archive/sha256.h"
#include "core/dicom/instance_file.h"
#include "core/dicom/series.h"
#include "core/protocol/exam_manifest.h"

namespace divitor::testing {

namespace fs = std::filesystem;

const fs::path& phantomPair() {
  static TempDir dir("divitor-renderd-phantom");
  static std::once_flag once;
  std::call_once(once, [] {
    const auto r = run({binaryPath("divitor").string(), "phantom", "--pair", "--out", (dir.path() / "pair").string(),
                        "--seed", "7", "--tilt-x", "2"});
    if (r.exitCode != 0) throw std::runtime_error("divitor phantom --pair failed: " + r.err);
  });
  static const fs::path pair = dir.path() / "pair";
  return pair;
}

RenderdArchive::RenderdArchive(const RenderdOptions& o) {
  fs::create_directories(pending());
  std::string query;
  if (o.query) {
    queryPort_ = freeLoopbackPort();
    query = "  <scp aet=\"DIVITOR\" bind=\"127.0.0.1\" port=\"" + std::to_string(freeLoopbackPort()) +
            "\"/>\n  <query bind=\"127.0.0.1\" port=\"" + std::to_string(queryPort_) + "\" " + o.queryAttributes + "/>\n";
  }
  const std::string index =
      o.pgConnection.empty() ? "" : " index=\"postgresql\" connection=\"" + o.pgConnection + "\"";
  writeFile(config(), "<divitor>\n  <archive root=\"archive\"" + index + "/>\n  <renderd workers=\"" + std::to_string(o.workers) +
                          "\" window=\"" + o.window + "\" job-timeout=\"" + o.jobTimeout + "\" retries=\"" +
                          std::to_string(o.retries) + "\" retry-backoff=\"0s\" lease=\"" + o.lease +
                          "\" stop-timeout=\"" + o.stopTimeout + "\" poll=\"1s\"/>\n" + query + "  <log level=\"info\"/>\n</divitor>\n");
}

std::string RenderdArchive::addClinicKey(const std::string& clinic) const {
  const RunResult r = run({binaryPath("divitor").string(), "clinic", "add", clinic, "--config", config().string()},
                          std::chrono::seconds(30));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  std::string key = r.out;
  while (!key.empty() && (key.back() == '\n' || key.back() == '\r')) key.pop_back();
  return key;
}

std::unique_ptr<QueryServer> RenderdArchive::startQuery() const {
  EXPECT_NE(queryPort_, 0) << "RenderdOptions.query was not set";
  return std::make_unique<QueryServer>(config(), queryPort_, root() / "scp.log");
}

QueryServer::QueryServer(const fs::path& config, int port, const fs::path& log) : port_(port), dir_(log.parent_path()) {
  process_ = std::make_unique<Process>(
      std::vector<std::string>{binaryPath("divitor-scp").string(), "--config", config.string()}, std::vector<std::string>{},
      log);
  EXPECT_TRUE(waitForPort(port_)) << readFile(log);
}

std::string QueryServer::post(const std::string& key, const std::string& requestXml) const {
  const fs::path request = dir_ / "query-request.xml", body = dir_ / "query-response.xml";
  writeFile(request, requestXml);
  std::error_code ec;
  fs::remove(body, ec);
  const RunResult r = run({"curl", "-sS", "--max-time", "20", "-o", body.string(), "-X", "POST", "-H",
                           "Content-Type: application/xml", "-H", "Authorization: Bearer " + key, "--data-binary",
                           "@" + request.string(), "http://127.0.0.1:" + std::to_string(port_) + "/v1/xml"},
                          std::chrono::seconds(30));
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return fs::exists(body) ? readFile(body) : std::string();
}

batch::RenderBatch RenderdArchive::phantomBatch(const std::string& exam) const {
  batch::RenderBatch b;
  b.examCode = exam;
  b.clinic = "North";
  for (auto role : {batch::Arch::Maxillary, batch::Arch::Mandible}) {
    batch::BatchSeries s;
    s.role = role;
    s.directory = (phantomPair() / batch::archName(role)).string();
    const auto files = dicom::collectFiles({s.directory});
    const auto header = dicom::InstanceFile::open(files.at(0)).header();
    s.seriesUid = header.series.instanceUid;
    s.studyUid = header.study.instanceUid;
    s.instances = static_cast<int>(files.size());
    b.series.push_back(s);
  }
  return b;
}

fs::path RenderdArchive::drop(const batch::RenderBatch& b) const {
  const fs::path p = pending() / (b.examCode + ".render.xml");
  writeFile(p, batch::renderBatchToXml(b));
  return p;
}

void RenderdArchive::dropRaw(const std::string& exam, const std::string& xml) const {
  writeFile(pending() / (exam + ".render.xml"), xml);
}

std::vector<std::string> RenderdArchive::daemonArgv(const std::vector<std::string>& extra) const {
  std::vector<std::string> argv{binaryPath("divitor-renderd").string(), "--config", config().string()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

RunResult RenderdArchive::renderNow(const std::vector<std::string>& env) const {
  return run(daemonArgv({"--now"}), std::chrono::seconds(300), env);
}

std::unique_ptr<archive::ArchiveIndex> RenderdArchive::index() const {
  return archive::openIndex(config::loadConfig(config()).archive);
}

std::vector<std::string> verifyManifest(const fs::path& examDir) {
  const auto manifest = protocol::readExamManifest(examDir);
  std::vector<std::string> names;
  for (const auto& f : manifest.files) {
    const fs::path p = examDir / f.name;
    EXPECT_TRUE(fs::is_regular_file(p)) << f.name;
    if (!fs::is_regular_file(p)) continue;
    EXPECT_EQ(static_cast<std::int64_t>(fs::file_size(p)), f.size) << f.name;
    EXPECT_EQ(archive::sha256FileHex(p), f.sha256) << f.name;
    names.push_back(f.name);
  }
  return names;
}

}  // namespace divitor::testing
