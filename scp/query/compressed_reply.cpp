#include "scp/query/compressed_reply.h"

#include <cstdio>
#include <fstream>
#include <memory>
#include <vector>

#include "core/error/error.h"
#include "core/image/gzip.h"

namespace divitor::scp {

namespace {

bool endsWith(const std::string& s, std::string_view tail) {
  return s.size() >= tail.size() && std::string_view(s).substr(s.size() - tail.size()) == tail;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Calls f(item) for each comma-separated item.
template <class F>
void forEachItem(std::string_view list, F f) {
  while (!list.empty()) {
    const std::size_t comma = list.find(',');
    f(trim(list.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
}

std::string gzipBytes(const std::filesystem::path& path, std::uint64_t size) {
  std::vector<std::uint8_t> data(static_cast<std::size_t>(size));
  std::ifstream in(path, std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(data.size())))
    throwIo(path.string(), "cannot read the file to compress it");
  char* buffer = nullptr;
  std::size_t length = 0;
  std::FILE* out = open_memstream(&buffer, &length);
  if (!out) throwIo(path.string(), "cannot open a memory stream to compress it");
  std::unique_ptr<char, void (*)(void*)> owned(nullptr, &std::free);
  try {
    writeGzip(data, out, path.string(), GzipOptions{.level = 1, .threads = 1});
  } catch (...) {
    std::fclose(out);
    owned.reset(buffer);
    throw;
  }
  std::fclose(out);  // sets buffer and length
  owned.reset(buffer);
  return std::string(buffer, length);
}

}  // namespace

bool matchesEtag(std::string_view ifNoneMatch, std::string_view sha256) {
  bool match = false;
  forEachItem(ifNoneMatch, [&](std::string_view tag) {
    if (tag.substr(0, 2) == "W/") tag.remove_prefix(2);
    if (tag == "*") match = true;
    if (tag.size() >= 2 && tag.front() == '"' && tag.back() == '"') {
      std::string_view inner = tag.substr(1, tag.size() - 2);
      if (inner.size() == sha256.size() + 3 && inner.substr(sha256.size()) == ".gz") inner = inner.substr(0, sha256.size());
      if (inner == sha256) match = true;
    }
  });
  return match;
}

HttpReply notModified(HttpReply reply) {
  reply.status = 304;
  reply.body.clear();
  reply.file.reset();
  reply.zip.reset();
  return reply;
}

bool acceptsGzip(std::string_view acceptEncoding) {
  bool accepted = false;
  forEachItem(acceptEncoding, [&](std::string_view item) {
    const std::size_t semicolon = item.find(';');
    const std::string_view coding = trim(item.substr(0, semicolon));
    if (coding != "gzip" && coding != "*") return;
    bool zero = false;
    if (semicolon != std::string_view::npos) {
      std::string_view q = trim(item.substr(semicolon + 1));
      if (q.substr(0, 2) == "q=") {
        q.remove_prefix(2);
        zero = q.find_first_not_of("0.") == std::string_view::npos;
      }
    }
    if (coding == "gzip") accepted = !zero;
    else if (!zero) accepted = true;
  });
  return accepted;
}

void gzipIfAccepted(const HttpRequestView& request, const protocol::ArtifactFile& file, HttpReply& reply) {
  const std::string name = file.path.filename().string();
  const bool compressible = endsWith(name, ".ply") || endsWith(name, ".stl") || endsWith(name, ".obj") ||
                            endsWith(name, ".xml") || endsWith(name, ".csv");
  // HEAD announces the stored length; a GET may then come compressed (Vary: Accept-Encoding).
  if (reply.headOnly || !compressible || file.size > kMaxGzipBytes || file.size == 0 ||
      !acceptsGzip(request.acceptEncoding))
    return;
  for (auto& [header, value] : reply.headers)
    if (header == "ETag") value = "\"" + file.sha256 + ".gz\"";
  reply.headers.emplace_back("Content-Encoding", "gzip");
  reply.body = gzipBytes(file.path, file.size);
  reply.file.reset();
}

}  // namespace divitor::scp
