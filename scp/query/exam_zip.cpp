#include "scp/query/exam_zip.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "core/archive/sha256.h"
#include "core/protocol/byte_range.h"
#include "core/protocol/stored_zip.h"
#include "scp/query/compressed_reply.h"

namespace divitor::scp {

std::uint32_t ExamZips::crcOf(const protocol::ArtifactFile& file) {
  {
    std::lock_guard lock(mutex_);
    if (const auto it = crcBySha256_.find(file.sha256); it != crcBySha256_.end()) return it->second;
  }
  const std::uint32_t crc = protocol::fileCrc32(file.path);  // outside the lock: other exams go on
  std::lock_guard lock(mutex_);
  if (crcBySha256_.size() >= kMaxCachedCrcs) crcBySha256_.clear();
  crcBySha256_[file.sha256] = crc;
  return crc;
}

HttpReply ExamZips::reply(const HttpRequestView& request, const std::string& exam,
                          const std::vector<protocol::ArtifactFile>& files) {
  // The archive's bytes follow from the names and the contents: so does its ETag.
  archive::Sha256 identity;
  for (const protocol::ArtifactFile& f : files) {
    identity.update(f.name);
    identity.update("\n");
    identity.update(f.sha256);
    identity.update("\n");
  }
  const std::string etag = identity.hexDigest();

  HttpReply reply;
  reply.contentType = "application/zip";
  reply.headOnly = request.method == "HEAD";
  reply.headers.emplace_back("Accept-Ranges", "bytes");
  reply.headers.emplace_back("ETag", "\"" + etag + "\"");
  reply.headers.emplace_back("Cache-Control", "private, no-cache");
  reply.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + exam + ".zip\"");
  if (matchesEtag(request.ifNoneMatch, etag)) return notModified(std::move(reply));

  const auto started = std::chrono::steady_clock::now();
  std::vector<protocol::ZipEntry> entries;
  std::uint64_t bytes = 0;
  for (const protocol::ArtifactFile& f : files) {
    entries.push_back({exam + "/" + f.name, f.path, f.size, crcOf(f)});
    bytes += f.size;
  }
  auto zip = std::make_shared<const protocol::StoredZip>(protocol::layoutStoredZip(entries));
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  spdlog::info("query: exam={} zip of {} files, {} bytes (files {} bytes), laid out in {:.1f} ms from {}", exam,
               files.size(), zip->size, bytes, ms, request.remote);

  const std::uint64_t size = zip->size;
  if (request.range.empty()) {
    reply.zip = ZipSlice{std::move(zip), 0, size};
    return reply;
  }
  const auto range = protocol::parseByteRange(request.range, size);
  if (!range) {
    HttpReply refused = QueryRouter::errorReply(protocol::ErrorCode::RangeNotSatisfiable,
                                                "cannot serve range '" + std::string(request.range) + "' of " +
                                                    std::to_string(size) + " bytes");
    refused.headers.emplace_back("Content-Range", "bytes */" + std::to_string(size));
    return refused;
  }
  reply.status = 206;
  reply.headers.emplace_back("Content-Range", protocol::contentRange(*range, size));
  reply.zip = ZipSlice{std::move(zip), range->first, range->length()};
  return reply;
}

}  // namespace divitor::scp
