#include "core/dicom/hounsfield_conversion.h"

#include <gtest/gtest.h>

namespace divitor::dicom {
namespace {

PixelEncoding encoding(int allocated, int stored, int high, bool isSigned) {
  PixelEncoding e;
  e.bitsAllocated = allocated;
  e.bitsStored = stored;
  e.highBit = high;
  e.isSigned = isSigned;
  return e;
}

Rescale rescale(double slope, double intercept) {
  Rescale r;
  r.slope = slope;
  r.intercept = intercept;
  r.present = true;
  return r;
}

TEST(HounsfieldConversion, UnsignedTwelveBitsIgnoresOverlayBitsAbove) {
  const std::vector<uint16_t> raw = {0, 1, 0x0FFF, 0xF000 | 5};
  std::vector<int16_t> out(raw.size());
  storedToHu(std::span<const uint16_t>(raw), encoding(16, 12, 11, false), rescale(1, -1024), out);
  EXPECT_EQ(out, (std::vector<int16_t>{-1024, -1023, 4095 - 1024, 5 - 1024}));
}

TEST(HounsfieldConversion, SignedTwelveBitsIsSignExtended) {
  const std::vector<uint16_t> raw = {0x0FFF, 0x0800, 0x07FF, 0x0001};
  std::vector<int16_t> out(raw.size());
  storedToHu(std::span<const uint16_t>(raw), encoding(16, 12, 11, true), rescale(1, 0), out);
  EXPECT_EQ(out, (std::vector<int16_t>{-1, -2048, 2047, 1}));
}

TEST(HounsfieldConversion, HighBitAboveStoredBitsShiftsDown) {
  const std::vector<uint16_t> raw = {0x0010, 0xFFF0};  // 12 bits stored in bits 4..15
  std::vector<int16_t> out(raw.size());
  storedToHu(std::span<const uint16_t>(raw), encoding(16, 12, 15, false), rescale(1, 0), out);
  EXPECT_EQ(out, (std::vector<int16_t>{1, 4095}));
}

TEST(HounsfieldConversion, FractionalSlopeRoundsToNearestAndClamps) {
  const std::vector<uint16_t> raw = {0, 1, 2, 65535};
  std::vector<int16_t> out(raw.size());
  storedToHu(std::span<const uint16_t>(raw), encoding(16, 16, 15, false), rescale(0.5, -0.25), out);
  EXPECT_EQ(out, (std::vector<int16_t>{0, 0, 1, 32767}));  // -0.25, 0.25, 0.75, clamp(32767.25)
  storedToHu(std::span<const uint16_t>(raw), encoding(16, 16, 15, false), rescale(1, -40000), out);
  EXPECT_EQ(out[0], -32768);
}

TEST(HounsfieldConversion, EightAndThirtyTwoBits) {
  const std::vector<uint8_t> bytes = {0, 255, 128};
  std::vector<int16_t> out(3);
  storedToHu(std::span<const uint8_t>(bytes), encoding(8, 8, 7, true), rescale(1, 0), out);
  EXPECT_EQ(out, (std::vector<int16_t>{0, -1, -128}));
  const std::vector<uint32_t> words = {0xFFFFFFFFu, 1000, 70000};
  storedToHu(std::span<const uint32_t>(words), encoding(32, 32, 31, true), rescale(1, 0), out);
  EXPECT_EQ(out, (std::vector<int16_t>{-1, 1000, 32767}));
}

TEST(HounsfieldConversion, CodecValuesWithDisagreeingSign) {
  const std::vector<int32_t> values = {65535, 1, 32768};  // unsigned from the codec, signed in the header
  std::vector<int16_t> out(3);
  valuesToHu(values, false, encoding(16, 16, 15, true), rescale(1, -1024), out);
  EXPECT_EQ(out, (std::vector<int16_t>{-1 - 1024, 1 - 1024, -32768}));
  valuesToHu(values, true, encoding(16, 16, 15, true), rescale(1, 0), out);
  EXPECT_EQ(out, (std::vector<int16_t>{32767, 1, 32767}));
}

}  // namespace
}  // namespace divitor::dicom
