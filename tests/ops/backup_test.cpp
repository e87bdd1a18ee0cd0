// divitor archive backup / verify / restore against a running divitor-scp: a backup taken
// live, a corrupted byte and a deleted file named by verify, the backup restored whole.
#include <gtest/gtest.h>

#include <fstream>

#include "core/protocol/exam_manifest.h"
#include "tests/ingest/synthetic_series.h"
#include "tests/ops/ops_node.h"

namespace divitor::ops::testing {
namespace {

namespace fs = std::filesystem;
using ingest::testing::SyntheticSeries;

RunResult divitorCli(const Node& node, std::vector<std::string> args) {
  args.insert(args.begin(), divitor::testing::binaryPath("divitor").string());
  args.insert(args.end(), {"--config", node.config().string()});
  return divitor::testing::run(args, std::chrono::seconds(120));
}

void flipByte(const fs::path& file, std::uintmax_t offset) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(offset));
  char c = 0;
  f.get(c);
  f.seekp(static_cast<std::streamoff>(offset));
  f.put(static_cast<char>(c ^ 0x5a));
}

TEST(Backup, LiveBackupVerifyNamesCorruptAndMissingFilesRestoreBringsThemBack) {
  Node node;
  node.startScp();
  SyntheticSeries s;
  s.studyUid = "1.2.826.0.1.3680043.10.23.200";
  s.seriesUid = s.studyUid + ".1";
  s.slices = 4;
  s.blocks = {{1, 3}};
  const auto sent = node.storescu(ingest::testing::writeSyntheticSeries(s, node.dir() / "send"));
  ASSERT_EQ(storeStatuses(sent), std::vector<std::string>(4, "Success")) << sent.out << sent.err;
  // A published exam, as renderd leaves it: files and a manifest of their SHA-256.
  const fs::path exam = node.archive() / "exams" / "E1";
  fs::create_directories(exam / "teeth");
  divitor::testing::writeFile(exam / "maxillary.stl", std::string(5000, 's'));
  divitor::testing::writeFile(exam / "teeth" / "16.stl", std::string(300, 't'));
  protocol::writeExamManifest(exam, protocol::scanExamFolder(exam, "E1"));

  const RunResult clean = divitorCli(node, {"archive", "verify"});
  EXPECT_EQ(clean.exitCode, 0) << clean.out << clean.err;
  EXPECT_NE(clean.out.find("verified 4 instances, 2 files of 1 exams: all match"), std::string::npos) << clean.out;

  // A backup while the SCP runs; sha256sum accepts its manifest.
  const fs::path backup = node.dir() / "backup";
  const RunResult made = divitorCli(node, {"archive", "backup", backup.string()});
  ASSERT_EQ(made.exitCode, 0) << made.out << made.err;
  const std::string manifest = divitor::testing::readFile(backup / "MANIFEST.sha256");
  for (const std::string& listed : std::vector<std::string>{"  index.sqlite\n", "  exams/E1/manifest.xml\n", "  exams/E1/teeth/16.stl\n",
                                    "  dicom/" + s.studyUid + "/" + s.seriesUid + "/" + s.sopUid(3) + ".dcm\n"})
    EXPECT_NE(manifest.find(listed), std::string::npos) << listed << " not in\n" << manifest;
  const RunResult sums = divitor::testing::run({"sh", "-c", "cd '" + backup.string() + "' && sha256sum -c --quiet MANIFEST.sha256"});
  EXPECT_EQ(sums.exitCode, 0) << sums.out << sums.err;
  EXPECT_EQ(divitorCli(node, {"archive", "backup", backup.string()}).exitCode, 1) << "a backup overwrote another";

  // One corrupted byte in a stored dataset, a deleted instance, a corrupted exam file.
  const auto instance = [&](int k) {
    return node.archive() / "dicom" / s.studyUid / s.seriesUid / (s.sopUid(k) + ".dcm");
  };
  flipByte(instance(1), fs::file_size(instance(1)) - 10);
  fs::remove(instance(2));
  flipByte(exam / "teeth" / "16.stl", 7);
  const RunResult bad = divitorCli(node, {"archive", "verify"});
  EXPECT_EQ(bad.exitCode, 1) << bad.out;
  const std::string rel = "dicom/" + s.studyUid + "/" + s.seriesUid + "/";
  EXPECT_NE(bad.out.find(rel + s.sopUid(1) + ".dcm: dataset fingerprint differs"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find(rel + s.sopUid(2) + ".dcm: missing"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("exams/E1/teeth/16.stl: SHA-256 differs"), std::string::npos) << bad.out;
  EXPECT_EQ(bad.out.find(s.sopUid(0) + ".dcm:"), std::string::npos) << "an intact file was named: " << bad.out;
  EXPECT_NE(bad.out.find("3 problem(s)"), std::string::npos) << bad.out;

  // Restore: refused into a live archive, then done into an emptied one; verify is clean again.
  EXPECT_EQ(node.stopScp(), 0);
  const RunResult intoLive = divitorCli(node, {"archive", "restore", backup.string()});
  EXPECT_EQ(intoLive.exitCode, 1);
  EXPECT_NE(intoLive.err.find("move the current archive away"), std::string::npos) << intoLive.err;
  fs::rename(node.archive(), node.dir() / "archive.broken");
  // A corrupt backup is refused before anything is copied, naming the file.
  const fs::path backupFile = backup / "exams" / "E1" / "maxillary.stl";
  flipByte(backupFile, 0);
  const RunResult corrupt = divitorCli(node, {"archive", "restore", backup.string()});
  EXPECT_EQ(corrupt.exitCode, 1);
  EXPECT_NE(corrupt.err.find("maxillary.stl: corrupt"), std::string::npos) << corrupt.err;
  EXPECT_EQ(divitor::testing::countFiles(node.archive()), 0u);
  flipByte(backupFile, 0);
  const RunResult restored = divitorCli(node, {"archive", "restore", backup.string()});
  ASSERT_EQ(restored.exitCode, 0) << restored.out << restored.err;
  const RunResult after = divitorCli(node, {"archive", "verify"});
  EXPECT_EQ(after.exitCode, 0) << after.out;
  EXPECT_NE(after.out.find("verified 4 instances, 2 files of 1 exams: all match"), std::string::npos) << after.out;
  // The restored archive serves: the SCP starts on it and takes the next series.
  node.startScp();
  EXPECT_EQ(node.echoscu().exitCode, 0);
  EXPECT_EQ(node.stopScp(), 0) << node.logs();
}

}  // namespace
}  // namespace divitor::ops::testing
