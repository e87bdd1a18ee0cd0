#include "core/config/duration.h"

#include <charconv>
#include <cstdint>
#include <limits>
#include <string>

namespace divitor::config {

namespace {

// Splits "123unit" into the number and the unit; nullopt when there are no digits.
std::optional<std::pair<std::uint64_t, std::string_view>> splitNumber(std::string_view text) {
  std::uint64_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr == text.data()) return std::nullopt;
  return std::make_pair(value, text.substr(static_cast<std::size_t>(ptr - text.data())));
}

std::optional<std::uint64_t> multiply(std::uint64_t value, std::uint64_t factor) {
  if (factor != 0 && value > std::numeric_limits<std::uint64_t>::max() / factor) return std::nullopt;
  return value * factor;
}

}  // namespace

std::optional<std::chrono::milliseconds> parseDuration(std::string_view text) {
  const auto split = splitNumber(text);
  if (!split) return std::nullopt;
  const auto [value, unit] = *split;
  std::uint64_t factor = 0;
  if (unit.empty() || unit == "s") factor = 1000;
  else if (unit == "ms") factor = 1;
  else if (unit == "m") factor = 60'000;
  else if (unit == "h") factor = 3'600'000;
  else if (unit == "d") factor = 86'400'000;
  else return std::nullopt;
  const auto ms = multiply(value, factor);
  if (!ms || *ms > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) return std::nullopt;
  return std::chrono::milliseconds(static_cast<std::int64_t>(*ms));
}

std::optional<std::uint64_t> parseByteSize(std::string_view text) {
  const auto split = splitNumber(text);
  if (!split) return std::nullopt;
  const auto [value, unit] = *split;
  std::uint64_t factor = 0;
  if (unit.empty() || unit == "B") factor = 1;
  else if (unit == "KiB") factor = 1ull << 10;
  else if (unit == "MiB") factor = 1ull << 20;
  else if (unit == "GiB") factor = 1ull << 30;
  else if (unit == "TiB") factor = 1ull << 40;
  else if (unit == "kB") factor = 1000;
  else if (unit == "MB") factor = 1000'000;
  else if (unit == "GB") factor = 1000'000'000;
  else return std::nullopt;
  return multiply(value, factor);
}

}  // namespace divitor::config
