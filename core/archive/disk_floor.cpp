#include "core/archive/disk_floor.h"

#include <sys/statvfs.h>

#include "core/error/error.h"

namespace divitor::archive {

std::uint64_t freeBytes(const std::filesystem::path& path) {
  struct statvfs st {};
  if (::statvfs(path.c_str(), &st) != 0) throwIo(path.string(), "cannot read the free space (statvfs)");
  return static_cast<std::uint64_t>(st.f_bavail) * static_cast<std::uint64_t>(st.f_frsize);
}

DiskFloor::DiskFloor(std::filesystem::path path, std::uint64_t minFree, std::chrono::milliseconds recheck)
    : path_(std::move(path)), minFree_(minFree), recheck_(recheck) {}

DiskFloor::State DiskFloor::check() {
  const std::lock_guard lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (checkedAt_ && now - *checkedAt_ < recheck_) {
    State same = last_;
    same.changed = false;
    return same;
  }
  checkedAt_ = now;
  State next;
  try {
    next.free = freeBytes(path_);
    next.below = minFree_ > 0 && next.free < minFree_;
  } catch (const Error&) {
    next.free = 0;
    next.below = minFree_ > 0;
  }
  next.changed = next.below != last_.below;
  last_ = next;
  if (next.changed && onChange_) onChange_(next);
  return next;
}

}  // namespace divitor::archive
