#include "core/dicom/rle_codec.h"

#include <bit>
#include <vector>

#include "core/error/error.h"

namespace divitor::dicom {

namespace {

constexpr size_t kHeaderBytes = 64;
constexpr size_t kMaxSegments = 15;

uint32_t readLe32(std::span<const uint8_t> s, size_t at) {
  return static_cast<uint32_t>(s[at]) | (static_cast<uint32_t>(s[at + 1]) << 8) |
         (static_cast<uint32_t>(s[at + 2]) << 16) | (static_cast<uint32_t>(s[at + 3]) << 24);
}

// PackBits (G.3.1): a control byte n of 0..127 copies the next n+1 bytes, -1..-127
// repeats the next byte 1-n times, -128 is a no-op. Writes every `stride`-th byte of out.
// Returns the bytes written; throws when a run passes the end of the frame.
size_t unpackSegment(std::span<const uint8_t> seg, uint8_t* out, size_t count, size_t stride,
                     const std::string& where) {
  size_t in = 0, written = 0;
  while (in < seg.size() && written < count) {
    const auto n = static_cast<int8_t>(seg[in++]);
    if (n >= 0) {
      const size_t run = static_cast<size_t>(n) + 1;
      if (in + run > seg.size()) throwBadInput(where, "a literal run passes the end of its segment");
      if (written + run > count) throwBadInput(where, "a literal run passes the end of the frame");
      for (size_t k = 0; k < run; ++k) out[(written + k) * stride] = seg[in + k];
      in += run;
      written += run;
    } else if (n != -128) {
      const size_t run = static_cast<size_t>(1 - n);
      if (in >= seg.size()) throwBadInput(where, "a repeat run without its byte at the end of its segment");
      if (written + run > count) throwBadInput(where, "a repeat run passes the end of the frame");
      for (size_t k = 0; k < run; ++k) out[(written + k) * stride] = seg[in];
      ++in;
      written += run;
    }
  }
  return written;
}

}  // namespace

void decodeRleFrame(std::span<const uint8_t> stream, const RleFrameLayout& layout, std::span<uint8_t> out,
                    const std::string& fileWhere, size_t frame) {
  const std::string where = fileWhere + ": (7FE0,0010) PixelData: frame " + std::to_string(frame) + " (RLE)";
  const size_t bytesPerSample = static_cast<size_t>(layout.bytesPerSample);
  const size_t samples = static_cast<size_t>(layout.samplesPerPixel);
  const size_t expectedSegments = samples * bytesPerSample;
  if (out.size() != layout.pixels * expectedSegments)
    throw Error(ErrorKind::Internal, where, "output of " + std::to_string(out.size()) + " bytes for the frame's " +
                                                std::to_string(layout.pixels * expectedSegments));
  if (stream.size() < kHeaderBytes) throwBadInput(where, "the stream holds " + std::to_string(stream.size()) +
                                                             " bytes, less than the 64-byte RLE header");
  const uint32_t segments = readLe32(stream, 0);
  if (segments != expectedSegments || segments > kMaxSegments)
    throwBadInput(where, "the RLE header declares " + std::to_string(segments) + " segments where " +
                             std::to_string(samples) + " sample(s) of " + std::to_string(bytesPerSample) +
                             " byte(s) need " + std::to_string(expectedSegments));
  std::vector<size_t> offsets(segments + 1);
  for (uint32_t s = 0; s < segments; ++s) offsets[s] = readLe32(stream, 4 + 4 * static_cast<size_t>(s));
  offsets[segments] = stream.size();
  for (uint32_t s = 0; s < segments; ++s)
    if (offsets[s] < kHeaderBytes || offsets[s] > offsets[s + 1])
      throwBadInput(where, "segment " + std::to_string(s + 1) + " offset " + std::to_string(offsets[s]) +
                               " is outside the stream of " + std::to_string(stream.size()) +
                               " bytes or before the previous segment's end");
  const bool littleEndianHost = std::endian::native == std::endian::little;
  for (uint32_t s = 0; s < segments; ++s) {
    // Segments go sample by sample, most significant byte first.
    const size_t sample = s / bytesPerSample, significance = s % bytesPerSample;
    const size_t byteInSample = littleEndianHost ? bytesPerSample - 1 - significance : significance;
    uint8_t* first = out.data();
    size_t stride = 0;
    if (layout.planar) {
      first += sample * layout.pixels * bytesPerSample + byteInSample;
      stride = bytesPerSample;
    } else {
      first += sample * bytesPerSample + byteInSample;
      stride = samples * bytesPerSample;
    }
    const auto segment = stream.subspan(offsets[s], offsets[s + 1] - offsets[s]);
    const size_t got = unpackSegment(segment, first, layout.pixels, stride, where + " segment " + std::to_string(s + 1));
    if (got != layout.pixels)
      throwBadInput(where, "segment " + std::to_string(s + 1) + " decodes to " + std::to_string(got) + " of the frame's " +
                               std::to_string(layout.pixels) + " pixels");
  }
}

}  // namespace divitor::dicom
