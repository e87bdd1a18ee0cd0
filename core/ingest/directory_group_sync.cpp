#include "core/ingest/directory_group_sync.h"

#include "core/ingest/durable_file.h"

namespace divitor::ingest {

void DirectoryGroupSync::sync(const std::filesystem::path& directory) {
  std::unique_lock lock(mutex_);
  const std::string key = directory.string();
  Folder& folder = folders_[key];
  ++folder.users;
  const std::uint64_t ticket = ++folder.requested;
  std::exception_ptr failure;
  for (;;) {
    if (folder.completed >= ticket) break;
    if (folder.failedUpTo >= ticket) {
      failure = folder.failure;
      break;
    }
    if (folder.syncing) {
      done_.wait(lock);
      continue;
    }
    // This fsync starts after every ticket handed out so far was renamed: it covers them all.
    folder.syncing = true;
    const std::uint64_t covers = folder.requested;
    lock.unlock();
    std::exception_ptr error;
    try {
      syncDirectory(directory);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    folder.syncing = false;
    if (error) {
      folder.failedUpTo = covers;
      folder.failure = error;
    } else {
      folder.completed = covers;
    }
    done_.notify_all();
  }
  if (--folder.users == 0) folders_.erase(key);
  lock.unlock();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace divitor::ingest
