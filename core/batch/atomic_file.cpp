#include "core/batch/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <random>
#include <string>

#include "core/error/error.h"

namespace divitor::batch {

namespace {

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string uniqueSuffix() {
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  return std::to_string(::getpid()) + "." + std::to_string(rng() % 1000000000ull);
}

void writeAll(int fd, std::string_view bytes, const std::filesystem::path& tmp) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      throwIo(tmp.string(), "write failed");
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path dir = path.parent_path().empty() ? "." : path.parent_path();
  const std::filesystem::path tmp = dir / ("." + path.filename().string() + ".tmp." + uniqueSuffix());
  try {
    {
      Fd file{::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644)};
      if (file.fd < 0) throwIo(tmp.string(), "cannot create");
      writeAll(file.fd, bytes, tmp);
      if (::fsync(file.fd) != 0) throwIo(tmp.string(), "fsync failed");
      const int fd = file.fd;
      file.fd = -1;
      if (::close(fd) != 0) throwIo(tmp.string(), "close failed");
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) throwIo(path.string(), "rename failed");
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  Fd folder{::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)};
  if (folder.fd < 0 || ::fsync(folder.fd) != 0) throwIo(dir.string(), "fsync of the folder failed");
}

}  // namespace divitor::batch
