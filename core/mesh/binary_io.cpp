#include "core/mesh/binary_io.h"

#include <charconv>
#include <cstdio>
#include <memory>

#include <unistd.h>

namespace divitor::meshio {

std::string readWholeFile(const std::filesystem::path& path) {
  errno = 0;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!f) throwIo(path.string(), "cannot open");
  std::string bytes;
  char buffer[1 << 16];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, f.get())) > 0) bytes.append(buffer, n);
  if (std::ferror(f.get())) throwIo(path.string(), "read failed");
  return bytes;
}

void writeWholeFile(const std::filesystem::path& path, std::string_view bytes) {
  // Beside the target, then renamed: a reader never sees half a file.
  std::filesystem::path temp = path;
  temp += ".partial-" + std::to_string(::getpid());
  errno = 0;
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f) throwIo(path.string(), "cannot create");
  const size_t written = std::fwrite(bytes.data(), 1, bytes.size(), f);
  const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (written != bytes.size() || !flushed || !closed) {
    const int err = errno;
    std::remove(temp.c_str());
    errno = err;
    throwIo(path.string(), "write failed");
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(temp.c_str());
    errno = err;
    throwIo(path.string(), "cannot rename the written file into place");
  }
}

std::string exactDecimal(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace divitor::meshio
