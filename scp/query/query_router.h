#pragma once
// HTTP semantics of the query endpoint without the transport: which answer a request
// gets. POST /v1/xml → one protocol response; GET (or HEAD) /v1/exams/{exam}/files/{name}
// → the artifact, whole or one byte range; GET /v1/exams/{exam}/zip → every file of the
// exam as one stored ZIP (exam_zip.h); GET / and /app/... → the viewer (static_files.h).
// Denied accesses are logged here (spdlog).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <memory>

#include "core/protocol/exam_service.h"
#include "core/protocol/stored_zip.h"
#include "scp/query/index_pool.h"

namespace divitor::scp {

class OpsRoutes;

struct HttpRequestView {
  std::string_view method, target, authorization, range, remote;  // remote: "ip:port" for logs
  std::string_view acceptEncoding, ifNoneMatch;  // gzip of files, 304 for a known ETag
  std::string_view body;
};

struct FileSlice {
  std::filesystem::path path;
  std::uint64_t offset = 0, length = 0;
};

// [offset, offset + length) of a laid-out ZIP (segment_body.h streams it).
struct ZipSlice {
  std::shared_ptr<const protocol::StoredZip> zip;
  std::uint64_t offset = 0, length = 0;
};

struct HttpReply {
  int status = 200;
  std::string contentType = "application/xml; charset=utf-8";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
  std::optional<FileSlice> file;  // the body comes from this file instead of `body`
  std::optional<ZipSlice> zip;     // or from this ZIP
  bool headOnly = false;          // HEAD: headers as for GET, no body
};

class StaticFiles;
class ExamZips;

class QueryRouter {
 public:
  // webDir: the built viewer (web/, <query web>); empty: no viewer, only the protocol.
  QueryRouter(IndexPool& pool, protocol::ServiceOptions options, std::filesystem::path webDir = {});
  ~QueryRouter();
  QueryRouter(QueryRouter&&) noexcept;

  // Never throws: failures become 500 with an XML error.
  HttpReply route(const HttpRequestView& request);

  // An XML error document with the status of its code (also for transport-level refusals).
  static HttpReply errorReply(protocol::ErrorCode code, const std::string& message);

  // false: a missing or wrong key is not logged here (the server counts them per address
  // and logs once per burst, BurstLog); other denials always are.
  void setLogKeyFailures(bool on) { logKeyFailures_ = on; }

  // GET /health and /metrics (scp/query/ops_routes.h), answered before the protocol's routes.
  void setOps(std::shared_ptr<OpsRoutes> ops) { ops_ = std::move(ops); }

 private:
  IndexPool& pool_;
  protocol::ServiceOptions options_;
  bool logKeyFailures_ = true;
  std::unique_ptr<StaticFiles> web_;  // null without a web folder
  std::unique_ptr<ExamZips> zips_;
  std::shared_ptr<OpsRoutes> ops_;

  HttpReply dispatch(const HttpRequestView& request);
  HttpReply getZip(const HttpRequestView& request, std::string_view exam);
  HttpReply postXml(const HttpRequestView& request);
  HttpReply getArtifact(const HttpRequestView& request, std::string_view exam, std::string_view name);
  std::optional<protocol::Caller> authenticate(protocol::ExamService& service, const HttpRequestView& request);
};

}  // namespace divitor::scp
