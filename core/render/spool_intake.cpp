#include "core/render/spool_intake.h"

#include <unistd.h>

#include <cstdio>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "core/batch/atomic_file.h"
#include "core/batch/exam_code.h"
#include "core/batch/render_batch.h"
#include "core/error/error.h"

namespace divitor::render {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kSuffix = ".render.xml";

// A job already stands for this file when it names the file and was created after the
// file's last change.
bool hasJob(const std::vector<archive::RenderJob>& jobs, const fs::path& file, archive::Timestamp mtime) {
  return std::any_of(jobs.begin(), jobs.end(), [&](const archive::RenderJob& j) {
    return fs::path(j.batchPath) == file && j.createdAt >= mtime;
  });
}

void ensureExam(archive::ArchiveIndex& index, const std::string& exam, const fs::path& file, archive::Timestamp now) {
  if (index.findExam(exam)) return;
  archive::Receipt receipt;
  try {
    receipt.clinic = batch::readRenderBatchFile(file).clinic;
  } catch (const Error&) {
    // Malformed: the exam is created without a clinic; its job will fail with the reason.
  }
  index.registerReceipt(exam, receipt, now);
}

}  // namespace

std::string examCodeOfBatchFile(const fs::path& file) {
  const std::string name = file.filename().string();
  if (name.size() <= kSuffix.size() || !name.ends_with(kSuffix)) return "";
  return name.substr(0, name.size() - kSuffix.size());
}

SpoolFolders spoolFolders(const fs::path& pendingDir) {
  const fs::path spool = pendingDir.parent_path();
  return {pendingDir, spool / "taken", spool / "rejected"};
}

namespace {
// A unique name in taken/ for this take of the file.
fs::path takenName(const fs::path& takenDir, const std::string& exam, archive::Timestamp now) {
  return takenDir / (exam + "." + std::to_string(now) + "." + std::to_string(::getpid()) + ".render.xml");
}
}  // namespace

IntakeResult takeSpoolFiles(const SpoolFolders& spool, archive::ArchiveIndex& index, archive::Timestamp now,
                            archive::Timestamp minAgeMs) {
  IntakeResult result;
  std::error_code ec;
  if (!fs::is_directory(spool.pending, ec)) return result;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(spool.pending, ec))
    if (entry.is_regular_file() && entry.path().filename().string().ends_with(kSuffix)) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) return result;
  const auto jobs = index.listRenderJobs(std::nullopt);
  for (const auto& file : files) {
    const std::string exam = examCodeOfBatchFile(file);
    if (!batch::isValidExamCode(exam)) {
      fs::create_directories(spool.rejected);
      fs::rename(file, spool.rejected / file.filename(), ec);
      result.rejected.push_back(file.filename().string());
      continue;
    }
    archive::Timestamp mtime = 0;
    try {
      mtime = archive::fileModifiedAt(file);
    } catch (const Error&) {
      continue;  // taken by another daemon meanwhile
    }
    if (hasJob(jobs, file, mtime) || now - mtime < minAgeMs) continue;
    fs::create_directories(spool.taken);
    const fs::path taken = takenName(spool.taken, exam, now);
    if (::rename(file.c_str(), taken.c_str()) != 0) continue;  // another daemon took it first
    ensureExam(index, exam, taken, now);
    index.addRenderJob(exam, taken.string(), now);
    result.added.push_back(exam);
  }
  return result;
}

archive::RowId queueRerender(const SpoolFolders& spool, archive::ArchiveIndex& index, const std::string& exam,
                             const fs::path& batchFile, const std::string& reason, archive::Timestamp now) {
  const batch::RenderBatch b = batch::readRenderBatchFile(batchFile);
  if (b.examCode != exam)
    throwBadInput(batchFile.string(), "the batch renders exam " + b.examCode + ", not " + exam);
  if (!index.findExam(exam)) throwBadInput("exam " + exam, "not in the index");
  std::ifstream in(batchFile, std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (!in.good() && !in.eof()) throwIo(batchFile.string(), "cannot read");
  fs::create_directories(spool.taken);
  const fs::path taken = takenName(spool.taken, exam, now);
  batch::writeFileAtomically(taken, bytes);
  return index.addRenderJob(exam, taken.string(), now, reason);
}

}  // namespace divitor::render
