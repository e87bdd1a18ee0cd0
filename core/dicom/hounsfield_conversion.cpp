#include "core/dicom/hounsfield_conversion.h"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

namespace divitor::dicom {

namespace {

struct BitLayout {
  int shiftLeft = 0;   // moves HighBit to bit 31
  int shiftRight = 0;  // then brings BitsStored bits back down (sign-extending if signed)
  bool isSigned = false;
};

BitLayout layoutOf(const PixelEncoding& e) {
  const int stored = e.bitsStored > 0 ? e.bitsStored : e.bitsAllocated;
  const int high = std::max(e.highBit, stored - 1);
  return {31 - high, 32 - stored, e.isSigned};
}

bool integerRescale(const Rescale& r) {
  return r.slope == 1.0 && r.intercept == std::floor(r.intercept) && std::fabs(r.intercept) < 1e9;
}

int16_t clampToInt16(int64_t v) { return static_cast<int16_t>(std::clamp<int64_t>(v, -32768, 32767)); }
int16_t roundToInt16(double v) { return static_cast<int16_t>(std::floor(std::clamp(v, -32768.0, 32767.0) + 0.5)); }

template <typename Raw>
void convert(std::span<const Raw> raw, const PixelEncoding& encoding, const Rescale& rescale, std::span<int16_t> out) {
  const BitLayout bits = layoutOf(encoding);
  const auto left = static_cast<uint32_t>(bits.shiftLeft);
  const auto right = static_cast<uint32_t>(bits.shiftRight);
  const size_t n = std::min(raw.size(), out.size());
  const Raw* in = raw.data();
  int16_t* dst = out.data();
  if (integerRescale(rescale)) {
    // 8/16-bit values plus a modest intercept fit in int32: a loop the compiler vectorises.
    if (sizeof(Raw) <= 2 && std::fabs(rescale.intercept) < (1 << 20)) {
      const auto intercept = static_cast<int32_t>(rescale.intercept);
      if (bits.isSigned) {
        for (size_t i = 0; i < n; ++i)
          dst[i] = static_cast<int16_t>(std::clamp<int32_t>(
              (static_cast<int32_t>(static_cast<uint32_t>(in[i]) << left) >> right) + intercept, -32768, 32767));
      } else {
        for (size_t i = 0; i < n; ++i)
          dst[i] = static_cast<int16_t>(std::clamp<int32_t>(
              static_cast<int32_t>((static_cast<uint32_t>(in[i]) << left) >> right) + intercept, -32768, 32767));
      }
      return;
    }
    const auto intercept = static_cast<int64_t>(rescale.intercept);
    if (bits.isSigned) {
      for (size_t i = 0; i < n; ++i)
        dst[i] = clampToInt16(static_cast<int64_t>(static_cast<int32_t>(static_cast<uint32_t>(in[i]) << left) >> right) + intercept);
    } else {
      for (size_t i = 0; i < n; ++i)
        dst[i] = clampToInt16(static_cast<int64_t>((static_cast<uint32_t>(in[i]) << left) >> right) + intercept);
    }
    return;
  }
  const double slope = rescale.slope;
  const double intercept = rescale.intercept;
  if (bits.isSigned) {
    for (size_t i = 0; i < n; ++i)
      dst[i] = roundToInt16(static_cast<double>(static_cast<int32_t>(static_cast<uint32_t>(in[i]) << left) >> right) * slope + intercept);
  } else {
    for (size_t i = 0; i < n; ++i)
      dst[i] = roundToInt16(static_cast<double>((static_cast<uint32_t>(in[i]) << left) >> right) * slope + intercept);
  }
}

}  // namespace

void storedToHu(std::span<const uint8_t> raw, const PixelEncoding& e, const Rescale& r, std::span<int16_t> out) {
  convert(raw, e, r, out);
}
void storedToHu(std::span<const uint16_t> raw, const PixelEncoding& e, const Rescale& r, std::span<int16_t> out) {
  convert(raw, e, r, out);
}
void storedToHu(std::span<const uint32_t> raw, const PixelEncoding& e, const Rescale& r, std::span<int16_t> out) {
  convert(raw, e, r, out);
}

void valuesToHu(std::span<const int32_t> values, bool valuesSigned, const PixelEncoding& encoding,
                const Rescale& rescale, std::span<int16_t> out) {
  if (valuesSigned == encoding.isSigned) {
    // The codec's values are already the stored values.
    const size_t n = std::min(values.size(), out.size());
    for (size_t i = 0; i < n; ++i) out[i] = roundToInt16(static_cast<double>(values[i]) * rescale.slope + rescale.intercept);
    return;
  }
  // Sign disagrees with PixelRepresentation (some encoders): reinterpret the bits.
  std::vector<uint32_t> bits(values.size());
  for (size_t i = 0; i < values.size(); ++i) bits[i] = static_cast<uint32_t>(values[i]);
  PixelEncoding asStored = encoding;
  asStored.highBit = 0;  // values are right-aligned
  convert(std::span<const uint32_t>(bits), asStored, rescale, out);
}

}  // namespace divitor::dicom
