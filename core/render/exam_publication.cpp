#include "core/render/exam_publication.h"

#include <fcntl.h>
#include <linux/fs.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>

#include "core/error/error.h"

namespace divitor::render {

namespace fs = std::filesystem;

namespace {

constexpr const char* kStagingPrefix = ".render-";

void fsyncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) throwIo(dir.string(), "cannot open folder to fsync");
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throwIo(dir.string(), "fsync of folder failed");
}

// glibc 2.36 has renameat2, but call it through syscall() so older headers also build.
int exchange(const fs::path& a, const fs::path& b) {
  return static_cast<int>(::syscall(SYS_renameat2, AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE));
}

}  // namespace

fs::path makeStagingFolder(const fs::path& examsDir, const std::string& exam) {
  static std::atomic<int> counter{0};
  std::error_code ec;
  fs::create_directories(examsDir, ec);
  if (ec) throwIo(examsDir.string(), "cannot create exams folder: " + ec.message());
  for (int tries = 0; tries < 1000; ++tries) {
    const fs::path p = examsDir / (std::string(kStagingPrefix) + exam + "-" + std::to_string(::getpid()) + "-" +
                                   std::to_string(counter++));
    if (fs::create_directory(p, ec)) return p;
    if (ec) throwIo(p.string(), "cannot create staging folder: " + ec.message());
  }
  throwIo(examsDir.string(), "no free staging folder name");
}

void publishExam(const fs::path& staging, const fs::path& examsDir, const std::string& exam) {
  const fs::path target = examsDir / exam;
  errno = 0;
  if (::rename(staging.c_str(), target.c_str()) == 0) {
    fsyncDirectory(examsDir);
    return;
  }
  if (errno != EEXIST && errno != ENOTEMPTY) throwIo(target.string(), "cannot publish exam folder");
  errno = 0;
  if (exchange(staging, target) != 0) throwIo(target.string(), "cannot swap in the re-rendered exam folder");
  fsyncDirectory(examsDir);
  // staging now holds the previous version.
  std::error_code ec;
  fs::remove_all(staging, ec);
}

int removeStagingLeftovers(const fs::path& examsDir) {
  int removed = 0;
  std::error_code ec;
  if (!fs::is_directory(examsDir, ec)) return 0;
  for (const auto& entry : fs::directory_iterator(examsDir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(kStagingPrefix, 0) != 0) continue;
    std::error_code rmEc;
    fs::remove_all(entry.path(), rmEc);
    if (!rmEc) ++removed;
  }
  return removed;
}

}  // namespace divitor::render
