#pragma once
// One HTTP byte range (RFC 9110 §14) for resuming artifact downloads: "bytes=FIRST-",
// "bytes=FIRST-LAST", "bytes=-SUFFIX". Several ranges are not supported.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace divitor::protocol {

struct ByteRange {
  std::uint64_t first = 0, last = 0;  // inclusive; first <= last < size
  std::uint64_t length() const { return last - first + 1; }
  friend bool operator==(const ByteRange&, const ByteRange&) = default;
};

// nullopt: malformed, several ranges, or not satisfiable for a file of `size` bytes
// (the endpoint answers 416). LAST beyond the end is cut to size - 1.
std::optional<ByteRange> parseByteRange(std::string_view header, std::uint64_t size);
// "bytes FIRST-LAST/SIZE"
std::string contentRange(const ByteRange& range, std::uint64_t size);

}  // namespace divitor::protocol
