#pragma once
// Taking batch files from spool/pending/ into render jobs. The SCP writes a batch file
// and adds its job itself; a file dropped by hand has no job yet and gets one here. A
// file is taken again when it changed after its last job was created (a re-scan).
#include <filesystem>
#include <string>
#include <vector>

#include "core/archive/archive_index.h"

namespace divitor::render {

struct IntakeResult {
  std::vector<std::string> added;     // exam codes that got a job
  std::vector<std::string> rejected;  // files moved to spool/rejected/ (name not an exam code)
};

// Files named <exam>.render.xml in pendingDir. A name that is not a valid exam code is
// moved to rejectedDir. A malformed file still gets its job: the worker fails it with
// the parse error, which names the line. An exam unknown to the index is created from
// the batch file's clinic (as a receipt).
IntakeResult takeSpoolFiles(const std::filesystem::path& pendingDir, const std::filesystem::path& rejectedDir,
                            archive::ArchiveIndex& index, archive::Timestamp now);

// "<exam>.render.xml" → "<exam>", or "" when the name does not have that form.
std::string examCodeOfBatchFile(const std::filesystem::path& file);

}  // namespace divitor::render
