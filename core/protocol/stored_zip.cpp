#include "core/protocol/stored_zip.h"

#include <zlib.h>

#include <array>
#include <cstdio>
#include <limits>
#include <memory>
#include <set>

#include "core/error/error.h"

namespace divitor::protocol {

namespace {

constexpr std::uint32_t kMax32 = 0xFFFFFFFFu;
constexpr std::uint16_t kMax16 = 0xFFFFu;
constexpr std::uint16_t kVersionZip64 = 45, kVersionStored = 20;
constexpr std::uint16_t kUtf8Flag = 1u << 11;
constexpr std::uint16_t kDosDate1980 = (0 << 9) | (1 << 5) | 1;  // 1980-01-01

void put16(std::string& out, std::uint16_t v) {
  out.push_back(static_cast<char>(v & 0xFF));
  out.push_back(static_cast<char>(v >> 8));
}
void put32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void put64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
std::uint32_t clamp32(std::uint64_t v, bool zip64) { return zip64 ? kMax32 : static_cast<std::uint32_t>(v); }

// The zip64 extra field with the given 64-bit values (in the order APPNOTE 4.5.3 fixes).
std::string zip64Extra(const std::vector<std::uint64_t>& values) {
  std::string extra;
  put16(extra, 0x0001);
  put16(extra, static_cast<std::uint16_t>(8 * values.size()));
  for (std::uint64_t v : values) put64(extra, v);
  return extra;
}

}  // namespace

StoredZip layoutStoredZip(const std::vector<ZipEntry>& entries, bool forceZip64) {
  StoredZip zip;
  std::string central;
  std::set<std::string> names;
  std::uint64_t offset = 0;
  auto add = [&](std::string bytes) {
    if (bytes.empty()) return;
    offset += bytes.size();
    zip.segments.push_back(ZipSegment{std::move(bytes), {}, 0});
    zip.segments.back().size = zip.segments.back().bytes.size();
  };
  for (const ZipEntry& e : entries) {
    if (e.name.empty() || e.name.size() > kMax16) throwBadInput("zip entry '" + e.name.substr(0, 80) + "'", "name is empty or longer than 65535 bytes");
    if (!names.insert(e.name).second) throwBadInput("zip entry '" + e.name + "'", "listed twice");
    const std::uint64_t localOffset = offset;
    const bool bigSize = forceZip64 || e.size >= kMax32;
    const bool bigOffset = forceZip64 || localOffset >= kMax32;
    const std::uint16_t version = bigSize || bigOffset ? kVersionZip64 : kVersionStored;

    std::string local;
    put32(local, 0x04034b50);
    put16(local, version);
    put16(local, kUtf8Flag);
    put16(local, 0);  // stored
    put16(local, 0);  // time 00:00
    put16(local, kDosDate1980);
    put32(local, e.crc32);
    put32(local, clamp32(e.size, bigSize));
    put32(local, clamp32(e.size, bigSize));
    const std::string localExtra = bigSize ? zip64Extra({e.size, e.size}) : std::string();
    put16(local, static_cast<std::uint16_t>(e.name.size()));
    put16(local, static_cast<std::uint16_t>(localExtra.size()));
    local += e.name;
    local += localExtra;
    add(std::move(local));
    if (e.size > 0) {
      zip.segments.push_back(ZipSegment{{}, e.file, e.size});
      offset += e.size;
    }

    std::vector<std::uint64_t> big;
    if (bigSize) big.insert(big.end(), {e.size, e.size});
    if (bigOffset) big.push_back(localOffset);
    const std::string centralExtra = big.empty() ? std::string() : zip64Extra(big);
    put32(central, 0x02014b50);
    put16(central, static_cast<std::uint16_t>((3u << 8) | kVersionZip64));  // made by: Unix, 4.5
    put16(central, version);
    put16(central, kUtf8Flag);
    put16(central, 0);
    put16(central, 0);
    put16(central, kDosDate1980);
    put32(central, e.crc32);
    put32(central, clamp32(e.size, bigSize));
    put32(central, clamp32(e.size, bigSize));
    put16(central, static_cast<std::uint16_t>(e.name.size()));
    put16(central, static_cast<std::uint16_t>(centralExtra.size()));
    put16(central, 0);                 // comment
    put16(central, 0);                 // disk
    put16(central, 0);                 // internal attributes
    put32(central, 0100644u << 16);    // external: a regular file, rw-r--r--
    put32(central, clamp32(localOffset, bigOffset));
    central += e.name;
    central += centralExtra;
  }

  const std::uint64_t centralOffset = offset, centralSize = central.size(), count = entries.size();
  const bool zip64End = forceZip64 || count >= kMax16 || centralOffset >= kMax32 || centralSize >= kMax32;
  std::string end = std::move(central);
  if (zip64End) {
    const std::uint64_t recordOffset = centralOffset + centralSize;
    put32(end, 0x06064b50);
    put64(end, 44);  // the record's size after this field
    put16(end, (3u << 8) | kVersionZip64);
    put16(end, kVersionZip64);
    put32(end, 0);
    put32(end, 0);
    put64(end, count);
    put64(end, count);
    put64(end, centralSize);
    put64(end, centralOffset);
    put32(end, 0x07064b50);  // locator
    put32(end, 0);
    put64(end, recordOffset);
    put32(end, 1);
  }
  put32(end, 0x06054b50);
  put16(end, 0);
  put16(end, 0);
  put16(end, zip64End ? kMax16 : static_cast<std::uint16_t>(count));
  put16(end, zip64End ? kMax16 : static_cast<std::uint16_t>(count));
  put32(end, clamp32(centralSize, zip64End));
  put32(end, clamp32(centralOffset, zip64End));
  put16(end, 0);  // comment
  add(std::move(end));
  zip.size = offset;
  return zip;
}

std::uint32_t fileCrc32(const std::filesystem::path& file) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> in(std::fopen(file.c_str(), "rb"), &std::fclose);
  if (!in) throwIo(file.string(), "cannot open to compute its CRC-32");
  std::array<unsigned char, 1 << 16> buffer{};
  uLong crc = crc32(0L, Z_NULL, 0);
  while (true) {
    const std::size_t n = std::fread(buffer.data(), 1, buffer.size(), in.get());
    if (n > 0) crc = crc32(crc, buffer.data(), static_cast<uInt>(n));
    if (n < buffer.size()) break;
  }
  if (std::ferror(in.get())) throwIo(file.string(), "read failed while computing its CRC-32");
  return static_cast<std::uint32_t>(crc);
}

}  // namespace divitor::protocol
