#include "core/image/gzip.h"

#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#include "core/error/error.h"

namespace divitor {

namespace {

struct Chunk {
  std::vector<uint8_t> deflated;
  uLong crc = 0;
  size_t length = 0;
  bool failed = false;
};

// Raw deflate of one chunk; all but the last end with a sync flush so that the
// concatenation is one valid deflate stream.
void deflateChunk(std::span<const uint8_t> in, bool last, int level, Chunk& out) {
  out.length = in.size();
  out.crc = crc32(0L, in.data(), static_cast<uInt>(in.size()));
  z_stream z{};
  if (deflateInit2(&z, level, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    out.failed = true;
    return;
  }
  out.deflated.resize(deflateBound(&z, static_cast<uLong>(in.size())) + 16);
  z.next_in = const_cast<Bytef*>(in.data());
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = out.deflated.data();
  z.avail_out = static_cast<uInt>(out.deflated.size());
  const int rc = deflate(&z, last ? Z_FINISH : Z_SYNC_FLUSH);
  out.failed = last ? rc != Z_STREAM_END : (rc != Z_OK || z.avail_in != 0);
  out.deflated.resize(out.deflated.size() - z.avail_out);
  deflateEnd(&z);
}

void put(std::FILE* out, const void* bytes, size_t n, const std::string& where) {
  if (n && std::fwrite(bytes, 1, n, out) != n) throwIo(where, "write failed");
}

void putLe32(std::FILE* out, uint32_t v, const std::string& where) {
  const uint8_t b[4] = {static_cast<uint8_t>(v), static_cast<uint8_t>(v >> 8), static_cast<uint8_t>(v >> 16),
                        static_cast<uint8_t>(v >> 24)};
  put(out, b, 4, where);
}

}  // namespace

void writeGzip(std::span<const uint8_t> data, std::FILE* out, const std::string& where, const GzipOptions& options) {
  const int level = std::clamp(options.level, 1, 9);
  const size_t chunkBytes = std::max<size_t>(options.chunkBytes, 64 * 1024);
  const size_t threads = static_cast<size_t>(std::clamp(options.threads, 1, 64));
  const size_t chunks = std::max<size_t>(1, (data.size() + chunkBytes - 1) / chunkBytes);
  // Chunks are compressed in batches and written in order, so memory stays at a few chunks.
  const size_t batch = threads * 4;

  const uint8_t header[10] = {0x1f, 0x8b, 8, 0, 0, 0, 0, 0, static_cast<uint8_t>(level == 1 ? 4 : 0), 3};
  put(out, header, sizeof header, where);
  uLong crc = crc32(0L, Z_NULL, 0);
  std::vector<Chunk> pending(batch);
  for (size_t first = 0; first < chunks; first += batch) {
    const size_t count = std::min(batch, chunks - first);
    std::atomic<size_t> next{0};
    auto work = [&] {
      for (size_t i = next++; i < count; i = next++) {
        const size_t c = first + i;
        const size_t begin = c * chunkBytes;
        const size_t end = std::min(data.size(), begin + chunkBytes);
        deflateChunk(data.subspan(std::min(begin, data.size()), end > begin ? end - begin : 0), c + 1 == chunks, level,
                     pending[i]);
      }
    };
    std::vector<std::thread> pool;
    for (size_t t = 1; t < threads && t < count; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    for (size_t i = 0; i < count; ++i) {
      if (pending[i].failed) throwIo(where, "zlib could not compress the data");
      put(out, pending[i].deflated.data(), pending[i].deflated.size(), where);
      crc = crc32_combine(crc, pending[i].crc, static_cast<z_off_t>(pending[i].length));
    }
  }
  putLe32(out, static_cast<uint32_t>(crc), where);
  putLe32(out, static_cast<uint32_t>(data.size() & 0xffffffffu), where);
}

void gunzipInto(std::span<const uint8_t> compressed, std::span<uint8_t> out, const std::string& where) {
  z_stream z{};
  if (inflateInit2(&z, MAX_WBITS + 16) != Z_OK) throwIo(where, "zlib could not start inflating");
  const auto fail = [&](const std::string& what) {
    inflateEnd(&z);
    throwBadInput(where, what);
  };
  // zlib counts in uInt: feed and drain in pieces so that any size works.
  constexpr size_t kStep = 1u << 30;
  uint8_t dummy = 0;  // zlib refuses a null output pointer, even for no room
  size_t inPos = 0, outPos = 0;
  for (;;) {
    z.next_in = const_cast<Bytef*>(compressed.data() + inPos);
    z.avail_in = static_cast<uInt>(std::min(compressed.size() - inPos, kStep));
    z.next_out = out.empty() ? &dummy : out.data() + outPos;
    z.avail_out = static_cast<uInt>(std::min(out.size() - outPos, kStep));
    const uInt inBefore = z.avail_in, outBefore = z.avail_out;
    const int rc = inflate(&z, Z_NO_FLUSH);
    inPos += inBefore - z.avail_in;
    outPos += outBefore - z.avail_out;
    if (rc == Z_STREAM_END) {
      if (inPos == compressed.size()) break;
      inflateReset(&z);  // another gzip member follows
      continue;
    }
    if (rc == Z_OK) continue;
    if (rc == Z_BUF_ERROR && inPos == compressed.size())
      fail("gzip data is truncated (after " + std::to_string(outPos) + " of " + std::to_string(out.size()) + " bytes)");
    if (rc == Z_BUF_ERROR)
      fail("gzip data holds more than the " + std::to_string(out.size()) + " bytes the header declares");
    fail("gzip data is corrupt after " + std::to_string(outPos) + " of " + std::to_string(out.size()) + " bytes (" +
         (z.msg ? z.msg : "zlib error " + std::to_string(rc)) + ")");
  }
  inflateEnd(&z);
  if (outPos != out.size())
    throwBadInput(where, "gzip data holds " + std::to_string(outPos) + " bytes, the header declares " +
                             std::to_string(out.size()));
}

}  // namespace divitor
