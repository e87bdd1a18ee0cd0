#pragma once
// Conditional and compressed answers for the exam's files: an ETag of the file's SHA-256
// (If-None-Match → 304, the browser keeps its copy), and gzip Content-Encoding of a mesh or
// text file when the client accepts it and asks for the whole file (a Range is always
// served from the file as stored, so resumed offsets stay those of the manifest's bytes).
#include <string_view>

#include "core/protocol/exam_service.h"
#include "scp/query/query_router.h"

namespace divitor::scp {

// Files larger than this are sent as they are (compressed in memory, so bounded).
inline constexpr std::uint64_t kMaxGzipBytes = 64ull << 20;

// If-None-Match names this SHA-256 (as "<sha>" or "<sha>.gz", or *).
bool matchesEtag(std::string_view ifNoneMatch, std::string_view sha256);
// reply as 304: its headers kept, no body.
HttpReply notModified(HttpReply reply);
// Accept-Encoding allows gzip (a q=0 refuses it).
bool acceptsGzip(std::string_view acceptEncoding);
// Replaces reply's file by its gzip bytes when the client accepts gzip and the file is a
// mesh or text (.ply .stl .obj .xml .csv) of at most kMaxGzipBytes (level 1: the fastest,
// compression runs on the request's I/O thread); ETag "<sha>.gz".
void gzipIfAccepted(const HttpRequestView& request, const protocol::ArtifactFile& file, HttpReply& reply);

}  // namespace divitor::scp
