// The PostgreSQL index's own concerns: schema versions and migrations (the same steps as
// SQLite's, see migration_test.cpp), connecting, passwords that never reach a message.
#include <gtest/gtest.h>

#include <thread>

#include "core/archive/job_signal.h"
#include "core/archive/pg_index.h"
#include "core/archive/pg_schema.h"
#include "core/error/error.h"
#include "tests/archive/archive_fixture.h"
#include "tests/testing/postgres_cluster.h"

namespace divitor::archive {
namespace {

using testing::PostgresCluster;

struct PgSchemaTest : ::testing::Test {
  PostgresCluster& cluster = PostgresCluster::shared();
  std::string db = cluster.createDatabase();
  PgSettings settings{cluster.connection(db), {}};
};

TEST_F(PgSchemaTest, FromVersion1KeepsTheData) {
  {
    PgIndex v1(settings, {.migrateTo = 1});
    EXPECT_EQ(v1.schemaVersion(), 1);
  }
  cluster.execute(db, "INSERT INTO patients (patient_id) VALUES ('P1')");
  cluster.execute(db, "INSERT INTO studies (patient_id, study_uid) SELECT id, '1.2' FROM patients");
  cluster.execute(db,
                  "INSERT INTO series (study_id, series_uid, state, first_arrival, last_arrival) "
                  "SELECT id, '1.2.3', 'receiving', 1, 1 FROM studies");
  cluster.execute(db, "INSERT INTO instances (series_id, sop_uid, path, size, sha256, received_at) SELECT id, "
                      "'1.2.3.1', 'dicom/1.2/1.2.3/1.2.3.1.dcm', 10, '" + std::string(64, 'd') + "', 1 FROM series");
  cluster.execute(db, "INSERT INTO exams (code, state, created_at, updated_at) VALUES ('E1', 'queued', 1, 1)");
  cluster.execute(db, "INSERT INTO render_jobs (exam_id, batch_path, state, created_at, updated_at) "
                      "SELECT id, 'E1.render.xml', 'pending', 1, 1 FROM exams");
  PgIndex latest(settings);
  EXPECT_EQ(latest.schemaVersion(), kSchemaVersion);
  const auto instance = latest.findInstance("1.2.3.1");
  ASSERT_TRUE(instance);
  EXPECT_EQ(instance->path, "dicom/1.2/1.2.3/1.2.3.1.dcm");
  EXPECT_EQ(instance->fingerprint, "sha256:" + std::string(64, 'd'));  // v3 marks the old digests
  const auto job = latest.listRenderJobs(JobState::Pending);
  ASSERT_EQ(job.size(), 1u);
  EXPECT_EQ(job[0].notBefore, 0);  // v2's column, defaulted
  EXPECT_EQ(job[0].reason, "");    // v4's
}

TEST_F(PgSchemaTest, ReopeningAtTheLatestVersionChangesNothing) {
  { PgIndex a(settings); }
  { PgIndex b(settings); }
  PgIndex c(settings);
  EXPECT_EQ(c.schemaVersion(), kSchemaVersion);
  EXPECT_EQ(cluster.scalar(db, "SELECT count(*) FROM schema_version"), "1");
}

TEST_F(PgSchemaTest, NewerSchemaIsRefused) {
  { PgIndex index(settings); }
  cluster.execute(db, "UPDATE schema_version SET version = 99");
  try {
    PgIndex index(settings);
    FAIL() << "a newer schema was opened";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("newer"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(db), std::string::npos) << e.what();  // names the database
  }
}

TEST_F(PgSchemaTest, ForeignDatabaseIsRefused) {
  cluster.execute(db, "CREATE TABLE t (x INTEGER)");
  try {
    PgIndex index(settings);
    FAIL() << "a foreign database was opened";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("not a DIVITOR index"), std::string::npos) << e.what();
  }
  EXPECT_EQ(cluster.scalar(db, "SELECT to_regclass('schema_version') IS NULL"), "t");  // nothing created
}

TEST_F(PgSchemaTest, BadTargetIsUsage) {
  EXPECT_THROW(PgIndex(settings, {.migrateTo = kSchemaVersion + 1}), Error);
  EXPECT_THROW(PgIndex(settings, {.migrateTo = -1}), Error);
}

// Several nodes starting at once on a fresh database: the advisory lock lets one apply
// each step; every node ends at the latest version.
TEST_F(PgSchemaTest, NodesOpeningAFreshDatabaseAtOnce) {
  std::vector<std::thread> nodes;
  std::vector<std::string> errors(6);
  for (int i = 0; i < 6; ++i) {
    nodes.emplace_back([&, i] {
      try {
        PgIndex index(settings);
        if (index.schemaVersion() != kSchemaVersion) errors[i] = "wrong schema version";
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    });
  }
  for (auto& t : nodes) t.join();
  for (const std::string& e : errors) EXPECT_EQ(e, "");
  EXPECT_EQ(cluster.scalar(db, "SELECT count(*) FROM schema_version"), "1");
}

TEST_F(PgSchemaTest, UnreachableServerIsIoNamingTheDatabaseButNoPassword) {
  try {
    PgIndex index({"host=/nonexistent/socket dbname=lab password=s3cret-word", {}});
    FAIL() << "connected to nothing";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    const std::string what = e.what();
    EXPECT_NE(what.find("postgresql lab on /nonexistent/socket"), std::string::npos) << what;
    EXPECT_EQ(what.find("s3cret-word"), std::string::npos) << what;
  }
}

// Over TCP the cluster checks passwords (scram-sha-256): the password file's first line is
// the password; a wrong one is refused with a message that does not carry it.
TEST_F(PgSchemaTest, PasswordFromAFile) {
  cluster.execute("postgres", "DO $$ BEGIN CREATE ROLE lab LOGIN PASSWORD 'right-horse'; "
                              "EXCEPTION WHEN duplicate_object THEN NULL; END $$");
  cluster.execute("postgres", "GRANT ALL ON DATABASE " + db + " TO lab");
  cluster.execute(db, "GRANT ALL ON SCHEMA public TO lab");
  testing::TempDir dir("divitor-pgpass");
  const std::string tcp = "postgresql://lab@127.0.0.1:" + std::to_string(cluster.tcpPort()) + "/" + db;
  testing::writeFile(dir / "right", "right-horse\nsecond line ignored\n");
  testing::writeFile(dir / "wrong", "battery-staple\n");
  testing::writeFile(dir / "empty", "\n");
  {
    PgIndex index({tcp, dir / "right"});
    EXPECT_EQ(index.schemaVersion(), kSchemaVersion);
  }
  try {
    PgIndex index({tcp, dir / "wrong"});
    FAIL() << "a wrong password was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io);
    EXPECT_NE(std::string(e.what()).find("password authentication failed"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("battery-staple"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PgIndex({tcp, dir / "empty"}), Error);
  EXPECT_THROW(PgIndex({tcp, dir / "missing"}), Error);
}

// Render hosts wait on PgJobSignal: a pending job (new, retried, re-queued) wakes them at
// commit; without one the wait runs out.
TEST_F(PgSchemaTest, PendingJobsNotifyWaitingHosts) {
  PgIndex index(settings);
  PgJobSignal signal(settings);
  EXPECT_FALSE(signal.wait(std::chrono::milliseconds(100)));
  index.upsertExamForStudy({"E1", "E1", "P1", "", "20260101", "1.1"}, 0);
  EXPECT_FALSE(signal.wait(std::chrono::milliseconds(100)));  // an exam alone is no job
  index.addRenderJob("E1", "E1.render.xml", 1);
  EXPECT_TRUE(signal.wait(std::chrono::seconds(5)));
  EXPECT_FALSE(signal.wait(std::chrono::milliseconds(100)));  // drained
  const auto job = index.claimRenderJob("host-a:1", 2, std::chrono::milliseconds(60000));
  ASSERT_TRUE(job);
  EXPECT_FALSE(signal.wait(std::chrono::milliseconds(100)));  // running is not claimable
  EXPECT_EQ(index.requeueJobsOf("host-a:1", 3), 1);           // a host that died: pending again
  EXPECT_TRUE(signal.wait(std::chrono::seconds(5)));
}

}  // namespace
}  // namespace divitor::archive
