#pragma once
// The viewer's static files (web/, built by the `web` target): GET / is index.html, GET
// /app/NAME a file of its app/ folder. The folder is listed once at start (only those files
// are ever served, the path is never built from the URL), each with its SHA-256 as ETag and
// its precompressed NAME.gz sent when the client accepts gzip; a file rebuilt since (other
// size or time) is hashed again, so a rebuild while the daemon runs is served whole. No key is needed: the page
// holds no data; everything it shows comes through the authenticated API.
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

#include "scp/query/query_router.h"

namespace divitor::scp {

class StaticFiles {
 public:
  // Throws Io naming the folder when it has no index.html.
  explicit StaticFiles(std::filesystem::path dir);

  static bool serves(std::string_view path);  // "/", "/index.html" or "/app/..."
  HttpReply get(const HttpRequestView& request, std::string_view path) const;

 private:
  struct File {
    std::filesystem::path path, gzip;  // gzip empty: none
    std::uint64_t size = 0, gzipSize = 0;
    std::filesystem::file_time_type time{}, gzipTime{};
    std::string contentType, sha256;
  };
  mutable std::mutex mutex_;
  mutable std::map<std::string, File, std::less<>> files_;  // by URL path

  static File describe(const std::filesystem::path& path);
};

}  // namespace divitor::scp
