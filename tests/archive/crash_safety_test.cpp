// A writer killed with SIGKILL in the middle of its transactions leaves an index that opens,
// passes SQLite's integrity check, and holds every committed arrival whole.
#include <gtest/gtest.h>

#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "tests/archive/archive_fixture.h"

namespace divitor::archive {
namespace {

std::string integrityCheck(const std::filesystem::path& path) {
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA integrity_check", -1, &stmt, nullptr);
  std::string out;
  if (sqlite3_step(stmt) == SQLITE_ROW) out = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return out;
}

TEST(CrashSafety, KilledWriterLosesOnlyUncommittedWork) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  { SqliteIndex create(path); }
  for (int round = 0; round < 3; ++round) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // Its own connection, opened after fork. Writes until killed; never returns into gtest.
      try {
        SqliteIndex index(path);
        for (int i = 0;; ++i) {
          const std::string series = "1.2." + std::to_string(round) + "." + std::to_string(i / 50);
          index.recordArrival(makeArrival("1.2", series, series + "." + std::to_string(i), i), DuplicateAction::Keep);
          if (i % 7 == 0) index.upsertExamForStudy({"E" + std::to_string(round), "", "P", "", "2026", "1.2"}, i);
        }
      } catch (...) {
        _exit(3);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300 + 150 * round));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
  }
  EXPECT_EQ(integrityCheck(path), "ok");
  SqliteIndex index(path);
  EXPECT_EQ(index.schemaVersion(), kSchemaVersion);
  // Every series' count matches its instance rows: no half-applied arrival.
  std::map<std::string, std::int64_t> rows;
  RowId after = 0;
  std::size_t total = 0;
  while (true) {
    const auto page = index.listInstances(after, 1000);
    if (page.empty()) break;
    for (const auto& instance : page) ++rows[instance.seriesUid];
    total += page.size();
    after = page.back().id;
  }
  EXPECT_GT(total, 0u);
  for (const auto& [uid, count] : rows) EXPECT_EQ(index.findSeries(uid)->instanceCount, count) << uid;
  // The index still takes writes.
  EXPECT_EQ(index.recordArrival(makeArrival("1.3", "1.3.1", "1.3.1.1", 1), DuplicateAction::Keep).outcome,
            ArrivalResult::Inserted);
}

}  // namespace
}  // namespace divitor::archive
