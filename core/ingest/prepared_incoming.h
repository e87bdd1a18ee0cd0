#pragma once
// An empty file in incoming/ created for an association's next C-STORE before that C-STORE
// arrives, its creation synced on the store's pool while the sender reads its next file.
// The fdatasync after the transfer then no longer writes the new inode and its directory
// entry in incoming/ (ext4 without a journal syncs a new file's parent folder): about half
// of that fdatasync's time on one association. The bytes are still synced after the
// transfer, before the rename, as always. Unused, the file is removed.
#include <filesystem>

#include "core/ingest/blocking_call_pool.h"

namespace divitor::ingest {

class PreparedIncoming {
 public:
  PreparedIncoming() = default;
  PreparedIncoming(std::filesystem::path file, PendingCall synced);
  PreparedIncoming(PreparedIncoming&& other) noexcept;
  PreparedIncoming& operator=(PreparedIncoming&& other) noexcept;
  ~PreparedIncoming() { discard(); }

  bool empty() const { return file_.empty(); }

  // Waits for the creation's sync and hands the file over (the caller then consumes it, as
  // DurableStore::store does). When that sync failed the file is removed and an empty path
  // returned: a later fdatasync on a new descriptor might not report the error again, so the
  // caller receives into a fresh file, whose own sync then reports the disk's state.
  std::filesystem::path take();

 private:
  void discard();  // waits for the sync, removes an untaken file

  std::filesystem::path file_;
  PendingCall synced_;
};

}  // namespace divitor::ingest
