#pragma once
// An empty file in incoming/ created for an association's next C-STORE before that C-STORE
// arrives, while the sender reads its next file: creating a file takes 0.03 ms in a fresh
// archive but 0.5-1 ms on ext4 without a journal after many deletions (it scans the recently
// freed inodes), which is then off the store's path. Its creation is not synced: the fdatasync after the transfer makes
// the bytes and the inode durable, and the name that counts is the one the rename gives it
// under dicom/, whose folder is fsynced after (syncing the creation ahead cost a disk flush
// per instance and was no faster: README, Storage SCP). Unused, the file is removed.
#include <filesystem>

namespace divitor::ingest {

class PreparedIncoming {
 public:
  PreparedIncoming() = default;
  explicit PreparedIncoming(std::filesystem::path file) : file_(std::move(file)) {}
  PreparedIncoming(PreparedIncoming&& other) noexcept;
  PreparedIncoming& operator=(PreparedIncoming&& other) noexcept;
  ~PreparedIncoming() { discard(); }

  bool empty() const { return file_.empty(); }

  // Hands the file over (the caller then consumes it, as DurableStore::store does); an empty
  // path when none is prepared.
  std::filesystem::path take();

 private:
  void discard();  // removes an untaken file

  std::filesystem::path file_;
};

}  // namespace divitor::ingest
