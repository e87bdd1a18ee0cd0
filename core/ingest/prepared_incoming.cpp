#include "core/ingest/prepared_incoming.h"

#include <system_error>

namespace divitor::ingest {

namespace fs = std::filesystem;

PreparedIncoming::PreparedIncoming(PreparedIncoming&& other) noexcept : file_(std::move(other.file_)) {
  other.file_.clear();
}

PreparedIncoming& PreparedIncoming::operator=(PreparedIncoming&& other) noexcept {
  if (this != &other) {
    discard();
    file_ = std::move(other.file_);
    other.file_.clear();
  }
  return *this;
}

fs::path PreparedIncoming::take() {
  fs::path file = std::move(file_);
  file_.clear();
  return file;
}

void PreparedIncoming::discard() {
  if (file_.empty()) return;
  std::error_code ec;
  fs::remove(file_, ec);  // a name left in incoming/ is removed at the next start
  file_.clear();
}

}  // namespace divitor::ingest
