#include <gtest/gtest.h>

#include <sqlite3.h>

#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/error/error.h"
#include "tests/archive/archive_fixture.h"

namespace divitor::archive {
namespace {

void sqlExec(const std::filesystem::path& path, const char* statement) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(db, statement, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);
}

std::string pragmaText(const std::filesystem::path& path, const char* pragma) {
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(db, pragma, -1, &stmt, nullptr);
  std::string out;
  if (sqlite3_step(stmt) == SQLITE_ROW) out = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return out;
}

// An instance row as code of schema v1/v2 wrote it: a bare SHA-256 hex in the sha256 column.
void insertOldInstance(const std::filesystem::path& path, const std::string& sha256Hex) {
  sqlExec(path, "INSERT INTO patients (patient_id) VALUES ('P1')");
  sqlExec(path, "INSERT INTO studies (patient_id, study_uid) SELECT id, '1.2' FROM patients");
  sqlExec(path,
          "INSERT INTO series (study_id, series_uid, state, first_arrival, last_arrival) "
          "SELECT id, '1.2.3', 'receiving', 1, 1 FROM studies");
  const std::string insert =
      "INSERT INTO instances (series_id, sop_uid, path, size, sha256, received_at) "
      "SELECT id, '1.2.3.1', 'dicom/1.2/1.2.3/1.2.3.1.dcm', 10, '" + sha256Hex + "', 1 FROM series";
  sqlExec(path, insert.c_str());
}

TEST(Migration, FromVersion1KeepsTheData) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  {
    SqliteIndex v1(path, {.migrateTo = 1});
    EXPECT_EQ(v1.schemaVersion(), 1);
  }
  insertOldInstance(path, std::string(64, 'd'));
  // Rows written the way v1 code did (v1's render_jobs has no not_before yet).
  sqlExec(path,
          "INSERT INTO exams (code, accession, state, created_at, updated_at) "
          "VALUES ('ACC1', 'ACC1', 'queued', 5, 5)");
  sqlExec(path,
          "INSERT INTO render_jobs (exam_id, batch_path, state, created_at, updated_at) "
          "SELECT id, 'old.render.xml', 'pending', 7, 7 FROM exams WHERE code = 'ACC1'");
  SqliteIndex latest(path);
  EXPECT_EQ(latest.schemaVersion(), kSchemaVersion);
  EXPECT_EQ(latest.findInstance("1.2.3.1")->path, "dicom/1.2/1.2.3/1.2.3.1.dcm");
  EXPECT_EQ(latest.findExam("ACC1")->code, "ACC1");
  const auto job = latest.claimRenderJob("w", 10, std::chrono::milliseconds(100));
  ASSERT_TRUE(job);
  EXPECT_EQ(job->batchPath, "old.render.xml");
  EXPECT_EQ(job->notBefore, 0);
  // v2's features work on the migrated file.
  latest.setExamFields("ACC1", {{"box", "3"}}, 20);
  EXPECT_EQ(latest.findExam("ACC1")->supplementary.at("box"), "3");
}

TEST(Migration, ToVersion3MarksTheOldSha256Fingerprints) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  { SqliteIndex v2(path, {.migrateTo = 2}); }
  const std::string hex(64, 'e');
  insertOldInstance(path, hex);
  SqliteIndex latest(path);
  EXPECT_EQ(latest.findInstance("1.2.3.1")->fingerprint, "sha256:" + hex);
}

TEST(Migration, ReopeningAtTheLatestVersionChangesNothing) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  { SqliteIndex a(path); }
  { SqliteIndex b(path); }
  SqliteIndex c(path);
  EXPECT_EQ(c.schemaVersion(), kSchemaVersion);
}

// A state this build does not know (a newer schema's, a hand edit past the CHECK) is a
// broken row named by table and id, never read as another state.
TEST(Migration, AnUnknownStoredStateIsAnInternalErrorNamingTheRow) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  SqliteIndex index(path);
  index.upsertExamForStudy({"ACC1", "ACC1", "P1", "", "20260101", "1.2"}, 100);
  ASSERT_TRUE(index.findExam("ACC1"));
  sqlExec(path, "PRAGMA ignore_check_constraints = ON; UPDATE exams SET state = 'archived' WHERE code = 'ACC1'");
  try {
    index.findExam("ACC1");
    FAIL() << "read as a state";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Internal);
    EXPECT_NE(std::string(e.what()).find("exams row "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown state 'archived'"), std::string::npos) << e.what();
  }
}

TEST(Migration, ConnectionSettings) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  SqliteIndex index(path);
  EXPECT_EQ(pragmaText(path, "PRAGMA journal_mode"), "wal");  // persistent in the file
  EXPECT_EQ(pragmaText(path, "PRAGMA application_id"), "1145656916");
}

TEST(Migration, ForeignKeysAreEnforced) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  SqliteIndex index(path);
  // A job for an exam that does not exist cannot be added even through a direct insert
  // on a connection with foreign keys on (as SqliteIndex's own connection is).
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  sqlite3_exec(db, "PRAGMA foreign_keys = ON", nullptr, nullptr, nullptr);
  EXPECT_NE(sqlite3_exec(db,
                         "INSERT INTO render_jobs (exam_id, batch_path, state, created_at, updated_at) "
                         "VALUES (999, 'x', 'pending', 0, 0)",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
}

TEST(Migration, NewerSchemaIsRefused) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  { SqliteIndex index(path); }
  sqlExec(path, "UPDATE schema_version SET version = 99");
  try {
    SqliteIndex index(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("schema version 99 is newer"), std::string::npos) << e.what();
  }
}

TEST(Migration, ForeignDatabaseIsRefused) {
  testing::TempDir dir;
  const auto path = dir / "other.sqlite";
  sqlExec(path, "CREATE TABLE t (x INTEGER)");
  try {
    SqliteIndex index(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("not a DIVITOR index"), std::string::npos) << e.what();
  }
}

TEST(Migration, GarbageFileIsRefused) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  testing::writeFile(path, std::string(8192, 'x'));
  try {
    SqliteIndex index(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
  }
}

TEST(Migration, UnopenablePathIsIo) {
  try {
    SqliteIndex index("/nonexistent/dir/index.sqlite");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io) << e.what();
  }
}

TEST(Migration, BadTargetIsUsage) {
  testing::TempDir dir;
  EXPECT_THROW(SqliteIndex(dir / "i.sqlite", {.migrateTo = 0}), Error);
  EXPECT_THROW(SqliteIndex(dir / "j.sqlite", {.migrateTo = kSchemaVersion + 1}), Error);
}

TEST(Migration, TwoProcessesOpeningAFreshIndexAtOnce) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  std::vector<std::thread> threads;
  std::mutex mutex;
  std::vector<std::string> errors;
  for (int i = 0; i < 4; ++i)
    threads.emplace_back([&] {
      std::string error;
      try {
        SqliteIndex index(path);
        if (index.schemaVersion() != kSchemaVersion) error = "wrong schema version";
      } catch (const std::exception& e) {
        error = e.what();
      }
      if (error.empty()) return;
      std::lock_guard lock(mutex);
      errors.push_back(error);
    });
  for (auto& t : threads) t.join();
  EXPECT_TRUE(errors.empty()) << errors.size() << " opener(s) failed, first: " << errors.front();
}

// Another opener of a fresh index file holds its write lock (as the first opener does while it
// migrates) when we switch the file to WAL: SQLite answers that switch BUSY at once, without
// the busy handler (it would deadlock on our shared lock), so the switch must be retried.
class FreshFileWriter {
 public:
  explicit FreshFileWriter(const std::filesystem::path& path) {
    sqlite3_open(path.c_str(), &db_);
    sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr);
  }
  ~FreshFileWriter() { release(); }
  void release() {
    if (!db_) return;
    sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr);
    sqlite3_close(db_);
    db_ = nullptr;
  }

 private:
  sqlite3* db_ = nullptr;
};

TEST(Migration, WalSwitchWaitsForAWriterOfAFreshFile) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  FreshFileWriter writer(path);
  std::thread releaser([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    writer.release();
  });
  try {
    SqliteIndex index(path, {.busyTimeout = std::chrono::seconds(20)});
    EXPECT_EQ(index.schemaVersion(), kSchemaVersion);
  } catch (const std::exception& e) {
    ADD_FAILURE() << e.what();
  }
  releaser.join();
  EXPECT_EQ(pragmaText(path, "PRAGMA journal_mode"), "wal");
}

TEST(Migration, WalSwitchGivesUpAfterTheBusyTimeoutNamingTheFile) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  FreshFileWriter writer(path);
  try {
    SqliteIndex index(path, {.busyTimeout = std::chrono::milliseconds(200)});
    FAIL() << "opened while another connection holds the fresh file's write lock";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("journal_mode"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace divitor::archive

namespace divitor::archive {
namespace {

// Before the first step up, the index is copied beside itself (index.sqlite.vN.bak) with its
// data at the old version; a fresh index and a reopened current one make no copy.
TEST(Migration, TheIndexIsBackedUpBeforeASchemaMigration) {
  testing::TempDir dir;
  const auto path = dir / "index.sqlite";
  { SqliteIndex v1(path, {.migrateTo = 1}); }
  EXPECT_FALSE(std::filesystem::exists(dir / "index.sqlite.v0.bak")) << "a new index has nothing to keep";
  insertOldInstance(path, std::string(64, 'e'));
  { SqliteIndex latest(path); }
  const auto copy = dir / "index.sqlite.v1.bak";
  ASSERT_TRUE(std::filesystem::exists(copy));
  EXPECT_EQ(pragmaText(copy, "SELECT version FROM schema_version"), "1");
  EXPECT_EQ(pragmaText(copy, "SELECT path FROM instances"), "dicom/1.2/1.2.3/1.2.3.1.dcm");
  EXPECT_EQ(pragmaText(copy, "PRAGMA integrity_check"), "ok");
  const auto before = std::filesystem::last_write_time(copy);
  { SqliteIndex again(path); }
  EXPECT_EQ(std::filesystem::last_write_time(copy), before) << "reopening at the latest version copied again";
  std::size_t backups = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    backups += e.path().extension() == ".bak" ? 1 : 0;
  EXPECT_EQ(backups, 1u);
}

}  // namespace
}  // namespace divitor::archive
