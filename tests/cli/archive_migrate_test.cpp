// `divitor archive migrate`: a SQLite index copied into PostgreSQL, every row the same
// when read through the index interface, a dry run writing nothing, a non-empty target
// refused.
#include <gtest/gtest.h>

#include <regex>

#include "core/archive/pg_index.h"
#include "core/archive/sqlite_index.h"
#include "tests/archive/archive_fixture.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/testing.h"

namespace divitor {
namespace {

using namespace archive;
using testing::PostgresCluster;

struct ArchiveMigrateTest : ::testing::Test {
  testing::TempDir dir{"divitor-migrate"};
  PostgresCluster& cluster = PostgresCluster::shared();
  std::string db = cluster.createDatabase();
  std::filesystem::path config = dir / "divitor.xml";

  void SetUp() override {
    testing::writeFile(config, "<divitor><archive root=\"" + (dir / "archive").string() + "\"/></divitor>");
    std::filesystem::create_directories(dir / "archive");
    SqliteIndex index(dir / "archive" / "index.sqlite");
    for (int i = 1; i <= 3; ++i)
      index.recordArrival(makeArrival("1.2", i < 3 ? "1.2.3" : "1.2.4", "1.2.3." + std::to_string(i), i),
                          DuplicateAction::Keep);
    index.markSeriesComplete("1.2.3", "dicom/1.2/1.2.3/series.xml");
    index.setSeriesArch("1.2.3", batch::Arch::Mandible);
    index.upsertExamForStudy({"ACC1", "ACC1", "P1", "Doe^Jane", "20260101", "1.2"}, 5);
    index.attachSeriesToExam("1.2.3", "ACC1");
    index.registerReceipt("ACC1", {"North", "P1", "Doe^Jane", "20260102", "20260110", "it's 'quoted'"}, 6);
    index.setExamFields("ACC1", {{"shade", "A2"}, {"note", ""}}, 7);
    index.registerReceipt("E2", {"South", "P9", "", "", "", ""}, 8);
    index.addRenderJob("ACC1", "ACC1.render.xml", 9, "first");
    const auto job = index.claimRenderJob("host:1", 10, std::chrono::milliseconds(1000));
    index.finishRenderJob(job->id, "host:1", 11, "no occlusion");
    index.addRenderJob("ACC1", "ACC1.render.xml", 12, "marks placed by hand");
    index.addClinic("North", ClinicRole::Clinic, std::string(64, 'a'), 13);
    index.addClinic("Lab", ClinicRole::Lab, std::string(64, 'b'), 14);
    index.revokeClinic("Lab", 15);
  }

  testing::RunResult migrate(const std::vector<std::string>& extra) {
    std::vector<std::string> argv{testing::binaryPath("divitor").string(), "archive", "migrate", "--to", "postgresql",
                                  "--connection", cluster.connection(db), "--config", config.string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return testing::run(argv, std::chrono::seconds(120));
  }
};

TEST_F(ArchiveMigrateTest, DryRunThenCopyEveryRowVerified) {
  const auto dry = migrate({"--dry-run"});
  ASSERT_EQ(dry.exitCode, 0) << dry.out << dry.err;
  EXPECT_NE(dry.out.find("dry run:"), std::string::npos) << dry.out;
  EXPECT_TRUE(std::regex_search(dry.out, std::regex("\\n  instances +3 rows"))) << dry.out;
  EXPECT_EQ(cluster.scalar(db, "SELECT to_regclass('schema_version') IS NULL"), "t");  // nothing written

  const auto run = migrate({});
  ASSERT_EQ(run.exitCode, 0) << run.out << run.err;
  EXPECT_TRUE(std::regex_search(run.out, std::regex("\\n  exam_fields +1 rows  sha256 [0-9a-f]{64}  verified"))) << run.out;
  EXPECT_NE(run.out.find("verified"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("copied"), std::string::npos) << run.out;

  SqliteIndex source(dir / "archive" / "index.sqlite");
  PgIndex target({cluster.connection(db), {}});
  EXPECT_EQ(target.schemaVersion(), kSchemaVersion);
  for (int i = 1; i <= 3; ++i) EXPECT_EQ(target.findInstance("1.2.3." + std::to_string(i)), source.findInstance("1.2.3." + std::to_string(i)));
  EXPECT_EQ(target.findSeries("1.2.3"), source.findSeries("1.2.3"));
  EXPECT_EQ(target.findSeries("1.2.4"), source.findSeries("1.2.4"));
  EXPECT_EQ(target.findStudy("1.2"), source.findStudy("1.2"));
  EXPECT_EQ(target.findPatient("P1"), source.findPatient("P1"));
  EXPECT_EQ(target.findExam("ACC1"), source.findExam("ACC1"));
  EXPECT_EQ(target.findExam("E2"), source.findExam("E2"));
  EXPECT_EQ(target.listRenderJobs(std::nullopt), source.listRenderJobs(std::nullopt));
  EXPECT_EQ(target.listExamVersions("ACC1"), source.listExamVersions("ACC1"));
  EXPECT_EQ(target.listClinics(), source.listClinics());
  EXPECT_EQ(target.queryExams({}).exams, source.queryExams({}).exams);
  // The id sequences continue after the copied rows.
  const auto added = target.recordArrival(makeArrival("1.2", "1.2.4", "1.2.3.4", 20), DuplicateAction::Keep);
  EXPECT_EQ(added.instance.id, 4);
  // A second copy onto the now filled database is refused, naming the table.
  const auto again = migrate({});
  EXPECT_EQ(again.exitCode, 1) << again.out << again.err;
  EXPECT_NE(again.err.find("already in patients"), std::string::npos) << again.err;
}

TEST_F(ArchiveMigrateTest, BadArguments) {
  auto r = testing::run({testing::binaryPath("divitor").string(), "archive", "migrate", "--to", "mysql", "--connection",
                         "x", "--config", config.string()});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  r = testing::run({testing::binaryPath("divitor").string(), "archive", "migrate", "--to", "postgresql", "--config",
                    config.string()});
  EXPECT_EQ(r.exitCode, 2) << r.err;  // no --connection
  r = testing::run({testing::binaryPath("divitor").string(), "archive", "migrate", "--to", "postgresql", "--connection",
                    "host=/nonexistent dbname=x password=hunter22", "--config", config.string()});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_EQ(r.err.find("hunter22"), std::string::npos) << r.err;  // never printed
}

}  // namespace
}  // namespace divitor
