#include "core/archive/heartbeat.h"

#include <charconv>
#include <cstdint>
#include <fstream>
#include <sstream>

#include "core/batch/atomic_file.h"
#include "core/error/error.h"

namespace divitor::archive {

namespace {

constexpr std::size_t kMaxBytes = 4096;

std::int64_t parseInteger(const std::string& where, const std::string& key, const std::string& value,
                          std::int64_t max = INT64_MAX) {
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
  if (ec != std::errc() || end != value.data() + value.size() || v < 0 || v > max)
    throwBadInput(where, key + "='" + value + "' is not an integer in 0.." + std::to_string(max));
  return v;
}

}  // namespace

std::filesystem::path heartbeatPath(const std::filesystem::path& archiveRoot) { return archiveRoot / "renderd.heartbeat"; }

void writeHeartbeat(const std::filesystem::path& file, const Heartbeat& b) {
  std::ostringstream out;
  out << "owner=" << b.owner << "\nat=" << b.at << "\nwindow=" << (b.windowOpen ? "open" : "closed") << "\ndone=" << b.done
      << "\ntotal=" << b.total << "\neta=" << (b.eta ? std::to_string(*b.eta) : "") << "\nbelow-floor="
      << (b.belowFloor ? 1 : 0) << "\n";
  batch::writeFileAtomically(file, out.str());
}

std::optional<Heartbeat> readHeartbeat(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    if (!std::filesystem::exists(file)) return std::nullopt;
    throwIo(file.string(), "cannot open the heartbeat");
  }
  std::string bytes(kMaxBytes + 1, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  if (bytes.size() > kMaxBytes) throwBadInput(file.string(), "larger than " + std::to_string(kMaxBytes) + " bytes");
  Heartbeat b;
  bool sawAt = false;
  std::istringstream lines(bytes);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    const std::string where = file.string() + ":" + std::to_string(number);
    const auto eq = line.find('=');
    if (eq == std::string::npos) throwBadInput(where, "not key=value");
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (key == "owner") b.owner = value;
    else if (key == "at") b.at = parseInteger(where, key, value), sawAt = true;
    else if (key == "window") {
      if (value != "open" && value != "closed") throwBadInput(where, "window is open or closed");
      b.windowOpen = value == "open";
    } else if (key == "done") b.done = static_cast<int>(parseInteger(where, key, value, INT32_MAX));
    else if (key == "total") b.total = static_cast<int>(parseInteger(where, key, value, INT32_MAX));
    else if (key == "eta") {
      if (!value.empty()) b.eta = parseInteger(where, key, value);
    } else if (key == "below-floor") {
      if (value != "0" && value != "1") throwBadInput(where, "below-floor is 0 or 1");
      b.belowFloor = value == "1";
    } else {
      throwBadInput(where, "unknown key '" + key + "'");
    }
  }
  if (!sawAt) throwBadInput(file.string(), "no at= line");
  return b;
}

}  // namespace divitor::archive
