#pragma once
// Test fixtures for the query protocol: finished exam folders as the render daemon
// publishes them (files + manifest.xml), and their rows in an archive index.
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>

#include "core/archive/archive_index.h"
#include "core/protocol/exam_manifest.h"

namespace divitor::testing {

// archive/exams/<code>/ with these files (name → bytes) and a manifest of them.
inline protocol::ExamManifest writeExamFolder(const std::filesystem::path& examsDir, const std::string& code,
                                              const std::map<std::string, std::string>& files,
                                              std::vector<protocol::Measurement> measurements = {}) {
  const std::filesystem::path dir = examsDir / code;
  for (const auto& [name, bytes] : files) {
    std::filesystem::create_directories((dir / name).parent_path());
    std::ofstream(dir / name, std::ios::binary) << bytes;
  }
  std::filesystem::create_directories(dir);
  protocol::ExamManifest manifest = protocol::scanExamFolder(dir, code, std::move(measurements));
  protocol::writeExamManifest(dir, manifest);
  return manifest;
}

// An exam row: with a clinic, through a lab receipt; without, as a scan that arrived
// before any receipt (it belongs to no clinic). Then set to `state`.
inline archive::ExamRecord indexExam(archive::ArchiveIndex& index, const std::string& code,
                                     const std::optional<std::string>& clinic, const std::string& patientId,
                                     const std::string& studyDate,
                                     archive::ExamState state = archive::ExamState::Finished,
                                     archive::Timestamp now = 1765000000000) {
  archive::ExamMatch match;
  match.code = code;
  match.accessionNumber = "ACC-" + code;
  match.patientId = patientId;
  match.patientName = "Name^" + patientId;
  match.studyDate = studyDate;
  match.studyUid = "1.2.826.0.1.3680043.10.1." + std::to_string(std::hash<std::string>{}(code) % 100000000);
  index.upsertExamForStudy(match, now);
  if (clinic) {
    archive::Receipt receipt;
    receipt.clinic = *clinic;
    receipt.patientId = patientId;
    receipt.patientName = "Name^" + patientId;
    receipt.receivedDate = studyDate;
    index.registerReceipt(code, receipt, now);
  }
  index.setExamState(code, state, now);
  return *index.findExam(code);
}

}  // namespace divitor::testing
