#pragma once
// Whole-file reads and bounds-checked little/big-endian scalar access for the mesh
// readers and writers: every read past the end is a BadInput naming the file and offset.
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/error/error.h"

namespace divitor::meshio {

// The file's bytes; Io error when it cannot be opened or read.
std::string readWholeFile(const std::filesystem::path& path);
// Writes bytes to a temporary file beside path, fsyncs it and renames it over path; Io
// error naming the path on failure (the temporary file is removed).
void writeWholeFile(const std::filesystem::path& path, std::string_view bytes);

template <typename T>
T byteSwapped(T v) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  std::memcpy(&v, b, sizeof(T));
  return v;
}

// Sequential reader over a byte buffer.
class ByteCursor {
 public:
  ByteCursor(std::string_view bytes, std::string where, size_t offset = 0)
      : bytes_(bytes), where_(std::move(where)), offset_(offset) {}
  size_t offset() const { return offset_; }
  size_t remaining() const { return bytes_.size() - offset_; }
  const std::string& where() const { return where_; }

  template <typename T>
  T read(bool bigEndian = false, const char* what = "value") {
    if (remaining() < sizeof(T))
      throwBadInput(where_, std::string("truncated at byte offset ") + std::to_string(offset_) + ": " + what + " needs " +
                                std::to_string(sizeof(T)) + " bytes, " + std::to_string(remaining()) + " left");
    T v;
    std::memcpy(&v, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    if (bigEndian != (std::endian::native == std::endian::big)) v = byteSwapped(v);
    return v;
  }

 private:
  std::string_view bytes_;
  std::string where_;
  size_t offset_;
};

// Appends a scalar in little-endian order.
template <typename T>
void appendLittleEndian(std::string& out, T v) {
  if constexpr (std::endian::native == std::endian::big) v = byteSwapped(v);
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

// v rounded to the nearest float. Through a volatile: GCC 12.2's SLP vectorizer at -O2
// drops a plain (double)(float)v round trip in loops over struct fields.
inline double roundToFloat(double v) {
  volatile float f = static_cast<float>(v);
  return f;
}

// Shortest text that reads back as the same double (std::to_chars).
std::string exactDecimal(double v);

}  // namespace divitor::meshio
