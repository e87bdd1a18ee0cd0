#pragma once
// The one writer of an exam's staging folder (README "Render daemon", Pipeline): every
// stage writes its files below it through the format writers (STL, PLY, NRRD, PNG, XML);
// this class undoes what a failed stage left behind, and before the exam is published
// fsyncs every file and folder and writes manifest.xml last, so an exam whose manifest
// says it is complete survives a power cut with all of its files.
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "core/protocol/exam_manifest.h"

namespace divitor::render {

class ExamFolder {
 public:
  // @pre dir exists and is empty (a staging folder, makeStagingFolder).
  explicit ExamFolder(std::filesystem::path dir);
  const std::filesystem::path& dir() const { return dir_; }

  // What a stage starts from: the files there now, and how many names were recorded.
  struct Mark {
    std::set<std::string> files;
    size_t recorded = 0;
  };
  Mark mark(const std::vector<std::string>& recorded) const;
  // Removes the files made since `mark` and forgets their names (a failed stage's half-written output).
  void rollback(const Mark& mark, std::vector<std::string>& recorded) const;

  // Removes empty sub-folders, fsyncs every file and folder below dir, then writes
  // manifest.xml (every file with size and SHA-256, the measurements and the missing
  // outputs) atomically and fsyncs dir. @throws Io naming the file.
  protocol::ExamManifest seal(const std::string& exam, std::vector<protocol::Measurement> measurements,
                              std::vector<protocol::MissingOutput> missing) const;

 private:
  std::filesystem::path dir_;
};

// fsyncs a file or folder. @throws Io naming it.
void fsyncPath(const std::filesystem::path& path);

}  // namespace divitor::render
