#pragma once
// An archive with a config, a phantom pair generated once per test binary, and helpers
// to drop batch files and run divitor-renderd.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/archive/archive_index.h"
#include "core/batch/render_batch.h"
#include "tests/testing/testing.h"

namespace divitor::testing {

// The phantom pair (maxillary/ and mandible/ series folders), made once.
const std::filesystem::path& phantomPair();

struct RenderdOptions {
  std::string window = "always";
  int workers = 1;
  int retries = 1;
  std::string jobTimeout = "120s";
  std::string lease = "5s";
  std::string stopTimeout = "20s";
  bool query = false;  // also configure divitor-scp's query endpoint (startQuery)
  std::string queryAttributes = {};  // more attributes of <query>, e.g. web="..."
  std::string pgConnection{};  // non-empty: the index on this PostgreSQL database instead of SQLite
};

// divitor-scp serving the archive's query endpoint on a free loopback port, stopped when destroyed.
class QueryServer {
 public:
  QueryServer(const std::filesystem::path& config, int port, const std::filesystem::path& log);
  // POSTs one request to /v1/xml with curl; returns the response body (empty when curl failed).
  std::string post(const std::string& key, const std::string& requestXml) const;

 private:
  int port_;
  std::filesystem::path dir_;
  std::unique_ptr<Process> process_;
};

class RenderdArchive {
 public:
  explicit RenderdArchive(const RenderdOptions& options = {});
  const std::filesystem::path& root() const { return dir_.path(); }
  std::filesystem::path archive() const { return dir_.path() / "archive"; }
  std::filesystem::path config() const { return dir_.path() / "divitor.xml"; }
  std::filesystem::path pending() const { return archive() / "spool" / "pending"; }
  std::filesystem::path examDir(const std::string& exam) const { return archive() / "exams" / exam; }

  // A batch of the phantom pair's two series for `exam`, dropped into spool/pending.
  batch::RenderBatch phantomBatch(const std::string& exam) const;
  std::filesystem::path drop(const batch::RenderBatch& b) const;
  void dropRaw(const std::string& exam, const std::string& xml) const;

  RunResult renderNow(const std::vector<std::string>& env = {}) const;
  std::vector<std::string> daemonArgv(const std::vector<std::string>& extra = {}) const;
  std::unique_ptr<archive::ArchiveIndex> index() const;  // the config's index (archive::openIndex)
  // With options.query: a clinic key made by `divitor clinic add`, and the endpoint.
  std::string addClinicKey(const std::string& clinic) const;
  std::unique_ptr<QueryServer> startQuery() const;
  std::string queryUrl() const { return "http://127.0.0.1:" + std::to_string(queryPort_); }

 private:
  TempDir dir_{"divitor-renderd"};
  int queryPort_ = 0;
};

// Every artifact of the manifest exists with its size and SHA-256; returns their names.
std::vector<std::string> verifyManifest(const std::filesystem::path& examDir);

}  // namespace divitor::testing
