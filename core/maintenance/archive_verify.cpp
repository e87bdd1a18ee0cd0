#include "core/maintenance/archive_verify.h"

#include "core/archive/sha256.h"
#include "core/error/error.h"
#include "core/ingest/dataset_fingerprint.h"
#include "core/ingest/received_instance.h"
#include "core/protocol/exam_manifest.h"

namespace divitor::maintenance {

namespace fs = std::filesystem;

namespace {

class Collector {
 public:
  Collector(VerifyReport& report, const std::function<void(const VerifyProblem&)>& progress)
      : report_(report), progress_(progress) {}
  void add(std::string path, std::string what) {
    report_.problems.push_back({std::move(path), std::move(what)});
    if (progress_) progress_(report_.problems.back());
  }

 private:
  VerifyReport& report_;
  const std::function<void(const VerifyProblem&)>& progress_;
};

void verifyInstances(archive::ArchiveIndex& index, const fs::path& root, VerifyReport& report, Collector& problems) {
  constexpr int kPage = 500;
  archive::RowId after = 0;
  for (;;) {
    const auto page = index.listInstances(after, kPage);
    for (const archive::InstanceRecord& row : page) {
      after = row.id;
      ++report.instancesChecked;
      const fs::path file = root / row.path;
      std::error_code ec;
      const auto size = fs::file_size(file, ec);
      if (ec) {
        problems.add(row.path, "missing (instance " + row.sopInstanceUid + ")");
        continue;
      }
      if (static_cast<std::int64_t>(size) != row.size) {
        problems.add(row.path, "size " + std::to_string(size) + ", recorded " + std::to_string(row.size));
        continue;
      }
      try {
        const auto instance = ingest::readReceivedInstance(file);
        if (ingest::datasetFingerprint(file, instance.datasetOffset) != row.fingerprint)
          problems.add(row.path, "dataset fingerprint differs from the recorded " + row.fingerprint);
      } catch (const Error& e) {
        problems.add(row.path, std::string("unreadable: ") + e.what());
      }
    }
    if (static_cast<int>(page.size()) < kPage) return;
  }
}

void verifyExams(const fs::path& root, VerifyReport& report, Collector& problems) {
  const fs::path exams = root / "exams";
  if (!fs::is_directory(exams)) return;
  std::vector<fs::path> folders;
  for (const auto& entry : fs::directory_iterator(exams))
    if (entry.is_directory() && fs::exists(entry.path() / protocol::kExamManifestFile)) folders.push_back(entry.path());
  std::sort(folders.begin(), folders.end());
  for (const fs::path& folder : folders) {
    ++report.examsChecked;
    const std::string rel = fs::relative(folder, root).generic_string();
    protocol::ExamManifest manifest;
    try {
      manifest = protocol::readExamManifest(folder);
    } catch (const Error& e) {
      problems.add(rel + "/" + protocol::kExamManifestFile, std::string("unreadable: ") + e.what());
      continue;
    }
    for (const protocol::Artifact& a : manifest.files) {
      ++report.examFilesChecked;
      const fs::path file = folder / a.name;
      std::error_code ec;
      const auto size = fs::file_size(file, ec);
      if (ec) {
        problems.add(rel + "/" + a.name, "missing (listed in manifest.xml)");
      } else if (static_cast<std::int64_t>(size) != a.size) {
        problems.add(rel + "/" + a.name, "size " + std::to_string(size) + ", manifest " + std::to_string(a.size));
      } else if (archive::sha256FileHex(file) != a.sha256) {
        problems.add(rel + "/" + a.name, "SHA-256 differs from manifest.xml");
      }
    }
  }
}

}  // namespace

VerifyReport verifyArchive(archive::ArchiveIndex& index, const fs::path& archiveRoot,
                           const std::function<void(const VerifyProblem&)>& progress) {
  VerifyReport report;
  Collector problems(report, progress);
  verifyInstances(index, archiveRoot, report, problems);
  verifyExams(archiveRoot, report, problems);
  return report;
}

}  // namespace divitor::maintenance
