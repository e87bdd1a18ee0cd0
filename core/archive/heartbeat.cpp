#include "core/archive/heartbeat.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <fstream>
#include <sstream>

#include "core/batch/atomic_file.h"
#include "core/error/error.h"

namespace divitor::archive {

namespace {

constexpr std::size_t kMaxBytes = 65536;  // a few dozen stages of ~80 bytes, with room
constexpr std::size_t kMaxStages = 256;

std::int64_t parseInteger(const std::string& where, const std::string& key, const std::string& value,
                          std::int64_t max = INT64_MAX) {
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
  if (ec != std::errc() || end != value.data() + value.size() || v < 0 || v > max)
    throwBadInput(where, key + "='" + value + "' is not an integer in 0.." + std::to_string(max));
  return v;
}

bool isStageName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (const char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '/' || c == '-' || c == '_')) return false;
  return true;
}

// "b0,b1,...,bN;SUM"
StageDurations parseStage(const std::string& where, const std::string& key, const std::string& value) {
  const auto semicolon = value.find(';');
  if (semicolon == std::string::npos) throwBadInput(where, key + " is not 'b0,...,bN;SUM'");
  StageDurations d;
  std::istringstream counts(value.substr(0, semicolon));
  std::string count;
  std::size_t i = 0;
  while (std::getline(counts, count, ',')) {
    if (i < d.buckets.size()) d.buckets[i] = static_cast<std::uint64_t>(parseInteger(where, key, count));
    ++i;
  }
  if (i != d.buckets.size())
    throwBadInput(where, key + " has not " + std::to_string(d.buckets.size()) + " bucket counts");
  const std::string sum = value.substr(semicolon + 1);
  const auto [end, ec] = std::from_chars(sum.data(), sum.data() + sum.size(), d.sum);
  if (ec != std::errc() || end != sum.data() + sum.size() || !(d.sum >= 0))
    throwBadInput(where, key + ": the sum '" + sum + "' is not a number of seconds");
  return d;
}


}  // namespace

const std::vector<double>& stageDurationBounds() {
  static const std::vector<double> bounds{0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 120, 300, 600, 1800, 3600};
  return bounds;
}

void StageDurations::observe(double seconds) {
  const std::vector<double>& bounds = stageDurationBounds();
  const auto at = std::lower_bound(bounds.begin(), bounds.end(), seconds);  // le: seconds <= bound
  ++buckets[static_cast<std::size_t>(at - bounds.begin())];
  sum += seconds;
}

std::uint64_t StageDurations::count() const {
  std::uint64_t n = 0;
  for (const std::uint64_t b : buckets) n += b;
  return n;
}

std::filesystem::path heartbeatDir(const std::filesystem::path& archiveRoot) { return archiveRoot / "heartbeats"; }

std::filesystem::path heartbeatPath(const std::filesystem::path& archiveRoot, const std::string& host) {
  if (host.empty()) throw Error(ErrorKind::Internal, "heartbeat", "no host name");
  std::string name = host;
  for (char& c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '_'))
      c = '_';
  if (name == "." || name == "..") name = "_";
  return heartbeatDir(archiveRoot) / (name + ".heartbeat");
}

std::string ownerHost(const std::string& owner) { return owner.substr(0, owner.rfind(':')); }

void writeHeartbeat(const std::filesystem::path& file, const Heartbeat& b) {
  std::ostringstream out;
  out << "owner=" << b.owner << "\nat=" << b.at << "\nwindow=" << (b.windowOpen ? "open" : "closed") << "\ndone=" << b.done
      << "\ntotal=" << b.total << "\neta=" << (b.eta ? std::to_string(*b.eta) : "") << "\nbelow-floor="
      << (b.belowFloor ? 1 : 0) << "\n";
  out.precision(17);
  for (const auto& [stage, d] : b.stages) {
    out << "stage." << stage << "=";
    for (std::size_t i = 0; i < d.buckets.size(); ++i) out << (i ? "," : "") << d.buckets[i];
    out << ";" << d.sum << "\n";
  }
  std::filesystem::create_directories(file.parent_path());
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
    } else if (key.rfind("stage.", 0) == 0) {
      const std::string stage = key.substr(6);
      if (!isStageName(stage)) throwBadInput(where, "'" + stage + "' is not a stage name");
      if (b.stages.size() >= kMaxStages) throwBadInput(where, "more than " + std::to_string(kMaxStages) + " stages");
      b.stages[stage] = parseStage(where, key, value);
    } else {
      throwBadInput(where, "unknown key '" + key + "'");
    }
  }
  if (!sawAt) throwBadInput(file.string(), "no at= line");
  return b;
}

std::vector<HeartbeatFile> readHeartbeats(const std::filesystem::path& archiveRoot) {
  std::vector<HeartbeatFile> out;
  std::error_code ec;
  std::vector<std::filesystem::path> files;
  for (std::filesystem::directory_iterator it(heartbeatDir(archiveRoot), ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".heartbeat") files.push_back(it->path());
  std::sort(files.begin(), files.end());
  for (const std::filesystem::path& file : files) {
    HeartbeatFile f{file, std::nullopt, ""};
    try {
      f.beat = readHeartbeat(file);
      if (!f.beat) continue;  // removed while listed
    } catch (const Error& e) {
      f.error = e.what();
    }
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace divitor::archive
