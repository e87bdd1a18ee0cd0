#include "core/archive/sqlite_backup.h"

#include <fcntl.h>
#include <unistd.h>

#include "core/archive/sqlite_connection.h"
#include "core/error/error.h"

namespace divitor::archive {

void backupSqliteIndex(SqliteConnection& db, const std::filesystem::path& to) {
  if (std::filesystem::exists(to)) throwIo(to.string(), "exists already: a backup never overwrites");
  try {
    db.prepare("VACUUM INTO ?").bind(1, to.string()).run();
  } catch (const Error& e) {
    throwIo(db.path().string() + " -> " + to.string(), std::string("VACUUM INTO failed: ") + e.detail());
  }
  const int fd = ::open(to.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    throwIo(to.string(), "cannot fsync the index backup");
  }
  ::close(fd);
}

void backupSqliteIndex(const std::filesystem::path& index, const std::filesystem::path& to) {
  if (!std::filesystem::exists(index)) throwIo(index.string(), "no index to back up");
  SqliteConnection db(index, 10000);
  backupSqliteIndex(db, to);
}

}  // namespace divitor::archive
