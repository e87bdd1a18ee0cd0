#include "scp/query/query_router.h"

#include <spdlog/spdlog.h>

#include "core/error/error.h"
#include "core/protocol/byte_range.h"
#include "core/protocol/request_xml.h"
#include "core/protocol/response_xml.h"
#include "scp/query/compressed_reply.h"
#include "scp/query/exam_zip.h"
#include "scp/query/security_headers.h"
#include "scp/query/static_files.h"
#include "scp/query/ops_routes.h"

namespace divitor::scp {

namespace {

using protocol::ErrorCode;

constexpr std::string_view kXmlPath = "/v1/xml";
constexpr std::string_view kExamsPrefix = "/v1/exams/";
constexpr std::string_view kFilesPart = "/files/";
constexpr std::string_view kZipPart = "/zip";

HttpReply xmlReply(const protocol::Response& response) {
  HttpReply reply;
  if (const auto* e = std::get_if<protocol::ErrorResponse>(&response)) reply.status = protocol::httpStatus(e->code);
  reply.body = protocol::responseXml(response);
  return reply;
}

std::string_view pathOf(std::string_view target) { return target.substr(0, target.find('?')); }

void logDenial(const HttpRequestView& request, const std::string& why) {
  spdlog::warn("query: denied {} {} from {}: {}", request.method, pathOf(request.target), request.remote, why);
}

}  // namespace

HttpReply QueryRouter::errorReply(ErrorCode code, const std::string& message) {
  HttpReply reply = xmlReply(protocol::ErrorResponse{code, message});
  if (code == ErrorCode::Unauthorized) reply.headers.emplace_back("WWW-Authenticate", "Bearer");
  return reply;
}

QueryRouter::QueryRouter(IndexPool& pool, protocol::ServiceOptions options, std::filesystem::path webDir)
    : pool_(pool),
      options_(std::move(options)),
      web_(webDir.empty() ? nullptr : std::make_unique<StaticFiles>(std::move(webDir))),
      zips_(std::make_unique<ExamZips>()) {}
QueryRouter::~QueryRouter() = default;
QueryRouter::QueryRouter(QueryRouter&&) noexcept = default;

HttpReply QueryRouter::route(const HttpRequestView& request) {
  HttpReply reply = dispatch(request);
  addSecurityHeaders(reply);
  return reply;
}

HttpReply QueryRouter::dispatch(const HttpRequestView& request) {
  try {
    if (ops_)
      if (auto reply = ops_->route(request)) return std::move(*reply);
    const std::string_view path = pathOf(request.target);
    if (web_ && StaticFiles::serves(path)) return web_->get(request, path);
    if (path == kXmlPath) {
      if (request.method != "POST") {
        HttpReply reply = errorReply(ErrorCode::BadRequest, "POST one XML request to /v1/xml");
        reply.status = 405;
        reply.headers.emplace_back("Allow", "POST");
        return reply;
      }
      return postXml(request);
    }
    if (path.substr(0, kExamsPrefix.size()) == kExamsPrefix) {
      const std::string_view rest = path.substr(kExamsPrefix.size());
      const std::size_t files = rest.find(kFilesPart);
      if (files != std::string_view::npos) {
        if (request.method != "GET" && request.method != "HEAD") {
          HttpReply reply = errorReply(ErrorCode::BadRequest, "artifacts are downloaded with GET");
          reply.status = 405;
          reply.headers.emplace_back("Allow", "GET, HEAD");
          return reply;
        }
        return getArtifact(request, rest.substr(0, files), rest.substr(files + kFilesPart.size()));
      }
      const std::size_t zip = rest.find('/');
      if (zip != std::string_view::npos && rest.substr(zip) == kZipPart) {
        if (request.method != "GET" && request.method != "HEAD") {
          HttpReply reply = errorReply(ErrorCode::BadRequest, "the exam's ZIP is downloaded with GET");
          reply.status = 405;
          reply.headers.emplace_back("Allow", "GET, HEAD");
          return reply;
        }
        return getZip(request, rest.substr(0, zip));
      }
    }
    return errorReply(ErrorCode::NotFound, "no such resource");
  } catch (const std::exception& e) {
    spdlog::error("query: {} {} from {} failed: {}", request.method, pathOf(request.target), request.remote, e.what());
    return errorReply(ErrorCode::Internal, "the server could not answer");
  }
}

std::optional<protocol::Caller> QueryRouter::authenticate(protocol::ExamService& service,
                                                          const HttpRequestView& request) {
  const auto key = protocol::bearerKey(request.authorization);
  if (!key) {
    if (logKeyFailures_) logDenial(request, request.authorization.empty() ? "no API key" : "malformed Authorization header");
    return std::nullopt;
  }
  auto caller = service.authenticate(*key);
  if (!caller && logKeyFailures_) logDenial(request, "unknown or revoked API key");
  return caller;
}

HttpReply QueryRouter::postXml(const HttpRequestView& request) {
  const IndexPool::Lease index = pool_.acquire();
  protocol::ExamService service(*index, options_);
  const auto caller = authenticate(service, request);
  if (!caller) return errorReply(ErrorCode::Unauthorized, "a valid API key is required (Authorization: Bearer KEY)");
  protocol::Request parsed;
  try {
    parsed = protocol::parseRequest(request.body, "request");
  } catch (const Error& e) {
    spdlog::info("query: refused request from {} ('{}'): {}", request.remote, caller->clinic, e.what());
    return errorReply(e.kind() == ErrorKind::Unsupported ? ErrorCode::UnsupportedVersion : ErrorCode::BadRequest,
                      e.what());
  }
  const protocol::Answer answer = service.answer(*caller, parsed);
  if (!answer.denial.empty()) logDenial(request, answer.denial);
  return xmlReply(answer.response);
}

HttpReply QueryRouter::getArtifact(const HttpRequestView& request, std::string_view exam, std::string_view name) {
  const IndexPool::Lease index = pool_.acquire();
  protocol::ExamService service(*index, options_);
  const auto caller = authenticate(service, request);
  if (!caller) return errorReply(ErrorCode::Unauthorized, "a valid API key is required (Authorization: Bearer KEY)");
  const protocol::ArtifactLookup found = service.findArtifact(*caller, exam, name);
  if (!found.denial.empty()) logDenial(request, found.denial);
  if (!found.file) return errorReply(ErrorCode::NotFound, "no such file");
  const protocol::ArtifactFile& file = *found.file;

  HttpReply reply;
  reply.contentType = "application/octet-stream";
  reply.headOnly = request.method == "HEAD";
  reply.headers.emplace_back("Accept-Ranges", "bytes");
  reply.headers.emplace_back("ETag", "\"" + file.sha256 + "\"");
  reply.headers.emplace_back("Cache-Control", "private, no-cache");
  reply.headers.emplace_back("Vary", "Accept-Encoding");
  if (matchesEtag(request.ifNoneMatch, file.sha256)) return notModified(std::move(reply));
  reply.file = FileSlice{file.path, 0, file.size};
  if (request.range.empty()) {
    gzipIfAccepted(request, file, reply);
    return reply;
  }
  const auto range = protocol::parseByteRange(request.range, file.size);
  if (!range) {
    HttpReply refused = errorReply(ErrorCode::RangeNotSatisfiable, "cannot serve range '" + std::string(request.range) +
                                                                       "' of " + std::to_string(file.size) + " bytes");
    refused.headers.emplace_back("Content-Range", "bytes */" + std::to_string(file.size));
    return refused;
  }
  reply.status = 206;
  reply.headers.emplace_back("Content-Range", protocol::contentRange(*range, file.size));
  reply.file = FileSlice{file.path, range->first, range->length()};
  return reply;
}

HttpReply QueryRouter::getZip(const HttpRequestView& request, std::string_view exam) {
  const IndexPool::Lease index = pool_.acquire();
  protocol::ExamService service(*index, options_);
  const auto caller = authenticate(service, request);
  if (!caller) return errorReply(ErrorCode::Unauthorized, "a valid API key is required (Authorization: Bearer KEY)");
  const protocol::ExamFilesLookup found = service.findExamFiles(*caller, exam);
  if (!found.denial.empty()) logDenial(request, found.denial);
  if (!found.files) return errorReply(ErrorCode::NotFound, "no such exam, or it is not published yet");
  return zips_->reply(request, found.exam, *found.files);
}

}  // namespace divitor::scp
