#pragma once
// renderd's heartbeat: a small file per render host in the archive root
// (heartbeats/<host>.heartbeat), rewritten atomically every few seconds by the daemon's
// loop, read by every SCP node for GET /health and /metrics (renderd has no network; the
// archive folder is shared by the nodes of a lab). Lines "key=value": owner, at, window,
// done, total, eta, below-floor, and one "stage.NAME=b0,b1,...,bN;SUM" per render stage:
// how many of its runs since the daemon started fell in each bucket of
// stageDurationBounds() (the last one: longer), and their total seconds.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/archive/records.h"

namespace divitor::archive {

// Upper bounds in seconds of the stage-duration buckets, ascending: 0.1 s .. 1 h.
const std::vector<double>& stageDurationBounds();

// One stage's durations: per-bucket counts (not cumulative; stageDurationBounds().size()+1
// of them, the last above the largest bound) and their sum.
struct StageDurations {
  std::vector<std::uint64_t> buckets = std::vector<std::uint64_t>(stageDurationBounds().size() + 1, 0);
  double sum = 0;
  void observe(double seconds);
  std::uint64_t count() const;
  friend bool operator==(const StageDurations&, const StageDurations&) = default;
};

struct Heartbeat {
  std::string owner;            // "<host>:<pid>"
  Timestamp at = 0;             // when it was written
  bool windowOpen = false;
  int done = 0, total = 0;      // the night so far: jobs ended (finished or failed) and all
  std::optional<Timestamp> eta; // the night's estimated end, once a job has finished
  bool belowFloor = false;      // not starting jobs: free space below <archive min-free>
  std::map<std::string, StageDurations> stages;  // by stage name ("maxillary/surface", ...)
  friend bool operator==(const Heartbeat&, const Heartbeat&) = default;
};

std::filesystem::path heartbeatDir(const std::filesystem::path& archiveRoot);
// The host's file: heartbeatDir / "<host>.heartbeat", the host name's characters outside
// [A-Za-z0-9._-] replaced by '_'. @pre host is not empty.
std::filesystem::path heartbeatPath(const std::filesystem::path& archiveRoot, const std::string& host);
// The host part of a lease owner "<host>:<pid>".
std::string ownerHost(const std::string& owner);

// Throws Io naming the file when it cannot be written.
void writeHeartbeat(const std::filesystem::path& file, const Heartbeat& beat);
// nullopt when the file does not exist; throws BadInput "FILE:LINE: ..." when malformed.
std::optional<Heartbeat> readHeartbeat(const std::filesystem::path& file);

// Every host's heartbeat in the archive, by file name; a file that cannot be read is kept
// with its error (the error names the file).
struct HeartbeatFile {
  std::filesystem::path file;
  std::optional<Heartbeat> beat;  // nullopt: error says why
  std::string error;
};
std::vector<HeartbeatFile> readHeartbeats(const std::filesystem::path& archiveRoot);

}  // namespace divitor::archive
