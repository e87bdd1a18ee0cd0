#pragma once
// Taking batch files from spool/pending/ into render jobs. The SCP writes a batch file
// and adds its job itself; a file dropped by hand has no job yet: it is moved to
// spool/taken/ (one rename, so of two daemons scanning at once only one takes it) and
// gets a job there. A file is taken again when it changed after its last job was
// created (a re-scan).
#include <filesystem>
#include <string>
#include <vector>

#include "core/archive/archive_index.h"

namespace divitor::render {

struct IntakeResult {
  std::vector<std::string> added;     // exam codes that got a job
  std::vector<std::string> rejected;  // files moved to spool/rejected/ (name not an exam code)
};

struct SpoolFolders {
  std::filesystem::path pending, taken, rejected;
};
// spool/pending, spool/taken, spool/rejected beside each other.
SpoolFolders spoolFolders(const std::filesystem::path& pendingDir);

// Files named <exam>.render.xml in pending that have not changed for minAgeMs (a file
// still being copied, or one the SCP is about to add a job for, waits). A name that is
// not a valid exam code is moved to rejected. A malformed file still gets its job: the
// worker fails it with the parse error, which names the line. An exam unknown to the
// index is created from the batch file's clinic (as a receipt).
IntakeResult takeSpoolFiles(const SpoolFolders& spool, archive::ArchiveIndex& index, archive::Timestamp now,
                            archive::Timestamp minAgeMs);

// Re-rendering an exam (`divitor rerender`): the batch (an edited copy of the exam's
// render.xml or teeth/tooth-grid.render.xml, or the one last rendered) is written into
// spool/taken/ atomically and gets a pending job with the reason, which the exam's next
// version keeps (ArchiveIndex::listExamVersions). The published version stays served until
// the new one is complete (exam_publication.h). Returns the job id.
// @throws BadInput naming the file when it is not a render batch of `exam`.
archive::RowId queueRerender(const SpoolFolders& spool, archive::ArchiveIndex& index, const std::string& exam,
                             const std::filesystem::path& batchFile, const std::string& reason, archive::Timestamp now);

// "<exam>.render.xml" → "<exam>", or "" when the name does not have that form.
std::string examCodeOfBatchFile(const std::filesystem::path& file);

}  // namespace divitor::render
