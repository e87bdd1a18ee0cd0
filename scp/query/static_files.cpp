#include "scp/query/static_files.h"

#include <spdlog/spdlog.h>

#include <cctype>

#include "core/archive/sha256.h"
#include "core/error/error.h"
#include "scp/query/compressed_reply.h"

namespace divitor::scp {

namespace {

namespace fs = std::filesystem;

constexpr std::string_view kAppPrefix = "/app/";

std::string contentTypeOf(const fs::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".json") return "application/json";
  return "application/octet-stream";
}

bool plainName(const std::string& name) {
  if (name.empty() || name.front() == '.') return false;
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') return false;
  return true;
}

}  // namespace

StaticFiles::File StaticFiles::describe(const fs::path& path) {
  File f;
  f.path = path;
  f.time = fs::last_write_time(path);
  f.size = fs::file_size(path);
  f.contentType = contentTypeOf(path);
  f.sha256 = archive::sha256FileHex(path);
  fs::path gz = path;
  gz += ".gz";
  std::error_code ec;
  if (fs::is_regular_file(gz, ec)) {
    f.gzip = gz;
    f.gzipSize = fs::file_size(gz);
    f.gzipTime = fs::last_write_time(gz);
  }
  return f;
}

StaticFiles::StaticFiles(fs::path dir) {
  auto add = [&](const std::string& url, const fs::path& path) { files_[url] = describe(path); };
  std::error_code ec;
  if (!fs::is_regular_file(dir / "index.html", ec))
    throwIo((dir / "index.html").string(), "the viewer's folder (<query web>) has no index.html; build the web target");
  add("/", dir / "index.html");
  add("/index.html", dir / "index.html");
  if (fs::is_directory(dir / "app", ec)) {
    for (const fs::directory_entry& e : fs::directory_iterator(dir / "app")) {
      const std::string name = e.path().filename().string();
      if (!e.is_regular_file() || !plainName(name) || e.path().extension() == ".gz") continue;
      add(std::string(kAppPrefix) + name, e.path());
    }
  }
  spdlog::info("query: serving the viewer from {} ({} files)", dir.string(), files_.size() - 1);
}

bool StaticFiles::serves(std::string_view path) {
  return path == "/" || path == "/index.html" || path.substr(0, kAppPrefix.size()) == kAppPrefix;
}

HttpReply StaticFiles::get(const HttpRequestView& request, std::string_view path) const {
  if (request.method != "GET" && request.method != "HEAD") {
    HttpReply reply = QueryRouter::errorReply(protocol::ErrorCode::BadRequest, "the viewer's files are read with GET");
    reply.status = 405;
    reply.headers.emplace_back("Allow", "GET, HEAD");
    return reply;
  }
  File f;
  {
    std::lock_guard lock(mutex_);
    const auto found = files_.find(path);
    if (found == files_.end()) return QueryRouter::errorReply(protocol::ErrorCode::NotFound, "no such resource");
    std::error_code ec, gzEc;
    const auto time = fs::last_write_time(found->second.path, ec);
    const auto size = fs::file_size(found->second.path, ec);
    bool changed = ec || time != found->second.time || size != found->second.size;
    if (!found->second.gzip.empty()) {
      changed = changed || fs::last_write_time(found->second.gzip, gzEc) != found->second.gzipTime ||
                fs::file_size(found->second.gzip, gzEc) != found->second.gzipSize || gzEc;
    }
    if (changed) {
      if (ec) {
        spdlog::error("query: the viewer's file {} is gone: {}", found->second.path.string(), ec.message());
        return QueryRouter::errorReply(protocol::ErrorCode::Internal, "the viewer's file could not be read");
      }
      found->second = describe(found->second.path);
    }
    f = found->second;
  }
  HttpReply reply;
  reply.contentType = f.contentType;
  reply.headOnly = request.method == "HEAD";
  // The gzip bytes are another representation: their own ETag (either matches below).
  const bool gzip = !f.gzip.empty() && acceptsGzip(request.acceptEncoding);
  reply.headers.emplace_back("ETag", "\"" + f.sha256 + (gzip ? ".gz" : "") + "\"");
  reply.headers.emplace_back("Cache-Control", "no-cache");
  reply.headers.emplace_back("Vary", "Accept-Encoding");
  if (matchesEtag(request.ifNoneMatch, f.sha256)) return notModified(std::move(reply));
  if (gzip) {
    reply.headers.emplace_back("Content-Encoding", "gzip");
    reply.file = FileSlice{f.gzip, 0, f.gzipSize};
  } else {
    reply.file = FileSlice{f.path, 0, f.size};
  }
  return reply;
}

}  // namespace divitor::scp
