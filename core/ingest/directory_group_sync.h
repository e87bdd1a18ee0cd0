#pragma once
// Group commit for directory fsyncs: one fsync of a directory makes durable every entry
// renamed into it before that fsync began, so concurrent stores into one series folder
// share fsyncs instead of queueing one each behind the disk. A caller returns only once
// an fsync that STARTED after its call has completed (its rename is then covered).
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>

namespace divitor::ingest {

class DirectoryGroupSync {
 public:
  // Precondition: the caller's rename into directory has returned. Throws Io (naming the
  // directory) when the fsync covering the caller failed. Thread-safe.
  void sync(const std::filesystem::path& directory);

 private:
  struct Folder {
    std::uint64_t requested = 0;  // tickets handed out
    std::uint64_t completed = 0;  // every ticket up to this one is durable...
    std::uint64_t failedUpTo = 0;  // ...or, up to this one, got the error below
    std::exception_ptr failure;
    bool syncing = false;
    int users = 0;  // callers inside sync(); the entry is dropped when none is left
  };

  std::mutex mutex_;
  std::condition_variable done_;
  std::map<std::string, Folder> folders_;
};

}  // namespace divitor::ingest
