#pragma once
// renderd's heartbeat: a small file in the archive root, rewritten atomically every few
// seconds by the daemon's loop, read by the SCP for GET /health and /metrics (renderd
// has no network). Lines "key=value": owner, at, window, done, total, eta, below-floor.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "core/archive/records.h"

namespace divitor::archive {

struct Heartbeat {
  std::string owner;            // "<host>:<pid>"
  Timestamp at = 0;             // when it was written
  bool windowOpen = false;
  int done = 0, total = 0;      // the night so far: jobs ended (finished or failed) and all
  std::optional<Timestamp> eta; // the night's estimated end, once a job has finished
  bool belowFloor = false;      // not starting jobs: free space below <archive min-free>
  friend bool operator==(const Heartbeat&, const Heartbeat&) = default;
};

std::filesystem::path heartbeatPath(const std::filesystem::path& archiveRoot);

// Throws Io naming the file when it cannot be written.
void writeHeartbeat(const std::filesystem::path& file, const Heartbeat& beat);
// nullopt when the file does not exist; throws BadInput "FILE:LINE: ..." when malformed.
std::optional<Heartbeat> readHeartbeat(const std::filesystem::path& file);

}  // namespace divitor::archive
