#pragma once
// A stored (uncompressed) ZIP archive laid out in advance, so that it can be streamed from
// the files themselves (no temporary copy) with an exact size and exact byte ranges: the
// headers are built from names, sizes and CRC-32s known beforehand, the data are the
// files' bytes. ZIP64 records are used for an entry, or for the end of the archive, only
// where a 32-bit field would overflow (or always, with forceZip64, for tests). Entries get
// a fixed time (1980-01-01 00:00): the same files always make the same bytes, so a ZIP
// can be resumed with Range across server restarts.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace divitor::protocol {

struct ZipEntry {
  std::string name;            // '/'-separated, stored as UTF-8
  std::filesystem::path file;  // read when streamed
  std::uint64_t size = 0;
  std::uint32_t crc32 = 0;
};

// Either literal header bytes or size bytes of a file from its start.
struct ZipSegment {
  std::string bytes;
  std::filesystem::path file;  // empty: the segment is `bytes`
  std::uint64_t size = 0;      // bytes.size() or the file's length
};

struct StoredZip {
  std::vector<ZipSegment> segments;  // in order; their sizes add up to size
  std::uint64_t size = 0;
};

// Throws BadInput naming the entry for an empty name, a name longer than 65535 bytes or
// more than one entry of a name.
StoredZip layoutStoredZip(const std::vector<ZipEntry>& entries, bool forceZip64 = false);

// The CRC-32 (ZIP's, zlib's) of a whole file; throws Io naming it when it cannot be read.
std::uint32_t fileCrc32(const std::filesystem::path& file);

}  // namespace divitor::protocol
