#pragma once
// The archive's free-space floor (<archive min-free>): below it the SCP refuses new
// C-STOREs (A700) and renderd starts no job, before the disk is actually full; both
// resume by themselves once space is back.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>

namespace divitor::archive {

// Bytes an unprivileged process may still write on the file system holding path
// (statvfs f_bavail). Throws Io naming the path when it cannot be asked.
std::uint64_t freeBytes(const std::filesystem::path& path);

class DiskFloor {
 public:
  // minFree 0: no floor (below() is always false). The file system is asked at most once
  // per `recheck`, so a caller may ask on every C-STORE.
  DiskFloor(std::filesystem::path path, std::uint64_t minFree,
            std::chrono::milliseconds recheck = std::chrono::milliseconds(1000));

  struct State {
    bool below = false;
    std::uint64_t free = 0;
    bool changed = false;  // this call saw it cross the floor (either way): log it once
  };
  // Thread-safe. A failing statvfs counts as below the floor (nothing is known to be free).
  State check();
  // Called (under the floor's lock, by whichever check() saw it) each time the floor is crossed.
  void setOnChange(std::function<void(const State&)> onChange) { onChange_ = std::move(onChange); }
  std::uint64_t minFree() const { return minFree_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::uint64_t minFree_;
  std::chrono::milliseconds recheck_;
  std::mutex mutex_;
  std::optional<std::chrono::steady_clock::time_point> checkedAt_;
  State last_;
  std::function<void(const State&)> onChange_;
};

}  // namespace divitor::archive
