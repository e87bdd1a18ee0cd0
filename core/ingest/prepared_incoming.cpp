#include "core/ingest/prepared_incoming.h"

#include <system_error>

namespace divitor::ingest {

namespace fs = std::filesystem;

PreparedIncoming::PreparedIncoming(fs::path file, PendingCall synced)
    : file_(std::move(file)), synced_(std::move(synced)) {}

PreparedIncoming::PreparedIncoming(PreparedIncoming&& other) noexcept
    : file_(std::move(other.file_)), synced_(std::move(other.synced_)) {
  other.file_.clear();
}

PreparedIncoming& PreparedIncoming::operator=(PreparedIncoming&& other) noexcept {
  if (this != &other) {
    discard();
    file_ = std::move(other.file_);
    synced_ = std::move(other.synced_);
    other.file_.clear();
  }
  return *this;
}

fs::path PreparedIncoming::take() {
  if (file_.empty()) return {};
  try {
    if (synced_.started()) synced_.get();
  } catch (...) {
    discard();
    return {};
  }
  fs::path file = std::move(file_);
  file_.clear();
  return file;
}

void PreparedIncoming::discard() {
  synced_.wait();
  if (file_.empty()) return;
  std::error_code ec;
  fs::remove(file_, ec);  // not synced: a name left in incoming/ is removed at the next start
  file_.clear();
}

}  // namespace divitor::ingest
