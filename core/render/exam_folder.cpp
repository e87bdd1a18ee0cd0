#include "core/render/exam_folder.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>

#include "core/error/error.h"

namespace divitor::render {

namespace fs = std::filesystem;

void fsyncPath(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throwIo(path.string(), "cannot open to fsync");
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throwIo(path.string(), "fsync failed");
}

ExamFolder::ExamFolder(fs::path dir) : dir_(std::move(dir)) {}

ExamFolder::Mark ExamFolder::mark(const std::vector<std::string>& recorded) const {
  Mark m;
  m.recorded = recorded.size();
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    if (e.is_regular_file()) m.files.insert(fs::relative(e.path(), dir_).generic_string());
  return m;
}

void ExamFolder::rollback(const Mark& m, std::vector<std::string>& recorded) const {
  std::vector<fs::path> made;
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    if (e.is_regular_file() && !m.files.count(fs::relative(e.path(), dir_).generic_string())) made.push_back(e.path());
  for (const fs::path& p : made) {
    std::error_code ec;
    fs::remove(p, ec);
    if (ec) throwIo(p.string(), "cannot remove the output of a failed stage: " + ec.message());
  }
  if (recorded.size() > m.recorded) recorded.resize(m.recorded);
}

protocol::ExamManifest ExamFolder::seal(const std::string& exam, std::vector<protocol::Measurement> measurements,
                                        std::vector<protocol::MissingOutput> missing) const {
  // Deepest first, so a folder is synced after what it holds.
  std::vector<fs::path> folders, files;
  for (const auto& e : fs::recursive_directory_iterator(dir_)) {
    if (e.is_directory()) folders.push_back(e.path());
    else if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(folders.begin(), folders.end(), [](const fs::path& a, const fs::path& b) {
    return std::distance(a.begin(), a.end()) > std::distance(b.begin(), b.end());
  });
  for (const fs::path& f : folders)
    if (fs::is_empty(f)) fs::remove(f);
  for (const fs::path& f : files) fsyncPath(f);
  for (const fs::path& f : folders)
    if (fs::exists(f)) fsyncPath(f);
  protocol::ExamManifest manifest = protocol::scanExamFolder(dir_, exam, std::move(measurements));
  manifest.missing = std::move(missing);
  protocol::writeExamManifest(dir_, manifest);  // temporary file, fsync, rename, fsync of dir
  return manifest;
}

}  // namespace divitor::render
