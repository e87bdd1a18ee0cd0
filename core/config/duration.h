#pragma once
// Durations and sizes as written in the config file: "30s", "90m", "1h", "2d", "500ms"
// (a bare integer is seconds); sizes "512MiB", "4GiB", "64KiB", "1000000" (bytes).
#include <chrono>
#include <cstdint>
#include <optional>
#include <string_view>

namespace divitor::config {

// nullopt when malformed, negative or overflowing.
std::optional<std::chrono::milliseconds> parseDuration(std::string_view text);
std::optional<std::uint64_t> parseByteSize(std::string_view text);

}  // namespace divitor::config
