#pragma once
// gzip (RFC 1952) for volume files. Writing compresses independent chunks on several
// threads and joins them into ONE gzip member, the way pigz does: every chunk but the
// last ends with a sync flush (byte-aligned, not final), the CRC-32s are combined. Any
// single-member gzip reader (teem/ITK NrrdIO, zlib, pynrrd) therefore reads it.
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>

namespace divitor {

struct GzipOptions {
  int level = 1;                   // zlib level 1..9: 1 is several times faster for a little more size
  int threads = 2;                 // compressing threads, the caller's included
  size_t chunkBytes = 1u << 20;    // input per independently compressed chunk
};

// Writes data as one gzip member to out. `where` names the output in errors (Io).
void writeGzip(std::span<const uint8_t> data, std::FILE* out, const std::string& where, const GzipOptions& options = {});

// Inflates gzip data (one or more concatenated members) into out, which must be filled
// exactly. Throws BadInput naming `where` for corrupt data or a size other than out's.
void gunzipInto(std::span<const uint8_t> compressed, std::span<uint8_t> out, const std::string& where);

}  // namespace divitor
