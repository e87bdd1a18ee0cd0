#include "core/ingest/durable_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

#include "core/error/error.h"

namespace divitor::ingest {

namespace fs = std::filesystem;

namespace {

// dataOnly: fdatasync, which still flushes the size and block map a reader needs, but not
// the timestamps.
void syncPath(const fs::path& path, int flags, bool dataOnly) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) throwIo(path.string(), "cannot open for fsync");
  if ((dataOnly ? ::fdatasync(fd) : ::fsync(fd)) != 0) {
    const int saved = errno;
    ::close(fd);
    errno = saved;
    throwIo(path.string(), "fsync failed");
  }
  ::close(fd);
}

}  // namespace

void syncFile(const fs::path& file) { syncPath(file, O_RDONLY, true); }

void syncDirectory(const fs::path& directory) { syncPath(directory, O_RDONLY | O_DIRECTORY, false); }

void createDirectoriesDurably(const fs::path& root, const fs::path& relative) {
  fs::path current = root;
  for (const fs::path& part : relative) {
    const fs::path next = current / part;
    if (::mkdir(next.c_str(), 0750) == 0) {
      syncDirectory(current);
    } else if (errno != EEXIST) {
      throwIo(next.string(), "cannot create directory");
    }
    current = next;
  }
}

void renameFile(const fs::path& from, const fs::path& to) {
  if (::rename(from.c_str(), to.c_str()) != 0) throwIo(to.string(), "cannot rename " + from.string() + " to it");
}

void renameDurably(const fs::path& from, const fs::path& to) {
  renameFile(from, to);
  syncDirectory(to.parent_path());
}

}  // namespace divitor::ingest
