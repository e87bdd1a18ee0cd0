#pragma once
// `divitor archive verify`: every stored instance against its index row (the file is there,
// its size and its dataset's fingerprint are the recorded ones) and every published exam's
// files against its manifest.xml (size and SHA-256). Reads only; safe while daemons run.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/archive/archive_index.h"

namespace divitor::maintenance {

struct VerifyProblem {
  std::string path;  // relative to the archive root, e.g. dicom/1.2/1.2.3/1.2.3.4.dcm
  std::string what;  // "missing", "size 1000, recorded 1200", "fingerprint differs", ...
};

struct VerifyReport {
  std::uint64_t instancesChecked = 0, examFilesChecked = 0, examsChecked = 0;
  std::vector<VerifyProblem> problems;
  bool ok() const { return problems.empty(); }
};

// progress, when set, is called for each problem as it is found.
VerifyReport verifyArchive(archive::ArchiveIndex& index, const std::filesystem::path& archiveRoot,
                           const std::function<void(const VerifyProblem&)>& progress = {});

}  // namespace divitor::maintenance
