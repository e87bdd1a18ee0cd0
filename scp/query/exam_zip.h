#pragma once
// GET /v1/exams/{exam}/zip: every file of the exam's manifest as one stored ZIP, streamed
// from the files (protocol::layoutStoredZip, segment_body.h), whole or one byte range, with
// an exact Content-Length. The local headers carry the CRC-32s (no data descriptors), so
// any range is exact bytes of one fixed archive; each file's CRC-32 is computed once, when
// the ZIP of an exam holding it is first asked for, and kept in memory by the file's
// SHA-256 (the same bytes always have the same CRC). Entries are named "<exam>/<name>".
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "core/protocol/exam_service.h"
#include "scp/query/query_router.h"

namespace divitor::scp {

class ExamZips {
 public:
  // The ZIP of these files (the exam's manifest, checked on disk by ExamService).
  HttpReply reply(const HttpRequestView& request, const std::string& exam,
                  const std::vector<protocol::ArtifactFile>& files);

 private:
  static constexpr std::size_t kMaxCachedCrcs = 200000;
  std::mutex mutex_;
  std::map<std::string, std::uint32_t> crcBySha256_;

  std::uint32_t crcOf(const protocol::ArtifactFile& file);
};

}  // namespace divitor::scp
