// The SQLite index held at scale: the hot statements of ingest (instance insert, series
// lookup and update), the series tracker, renderd's claims and the query endpoint (a
// clinic's exam list and filters, an exam's manifest, the lab's unfiltered list) search
// the index instead of scanning it. The same workload runs against two indexes filled by
// direct inserts, one ten times the other; each statement's virtual machine steps per run
// must stay flat between them (a scan grows tenfold), and no statement's plan may scan a
// table of rows that grow with the archive. Timings belong to bench/scale, not here.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <map>
#include <string>

#include "core/archive/sqlite_connection.h"
#include "core/archive/sqlite_index.h"
#include "tests/testing/testing.h"

namespace divitor::archive {
namespace {

std::string padded(long value, int width) {
  std::string s = std::to_string(value);
  return std::string(static_cast<std::size_t>(std::max(0, width - static_cast<int>(s.size()))), '0') + s;
}

// Finished exams by direct inserts through the index's tables, as bench/scale's fill does:
// per exam a patient, a study, two complete series of five instances, a finished job and a
// published version. Exam i is in clinic clinicOf(i).
template <typename ClinicOf>
void fill(const std::filesystem::path& path, const std::string& tag, long exams, ClinicOf clinicOf) {
  { SqliteIndex create(path); }
  SqliteConnection db(path, 10000);
  db.execute("BEGIN IMMEDIATE");
  for (long i = 0; i < exams; ++i) {
    const std::string n = tag + padded(i, 6);
    const std::string studyUid = "1.2.826.0.1.3680043.10.22." + std::to_string(i * 7919 % 100003) + "." +
                                 std::to_string(static_cast<int>(tag[0])) + "." + std::to_string(i);
    const std::string date = "2025" + padded(1 + i % 12, 2) + padded(1 + i / 12 % 28, 2);
    const Timestamp at = 1735689600000 + i * 60000;
    db.prepare("INSERT INTO patients (patient_id, name) VALUES (?, ?)").bind(1, "P" + n).bind(2, "Fill^" + n).run();
    const RowId patient = db.lastInsertRowId();
    db.prepare("INSERT INTO studies (patient_id, study_uid, date, accession) VALUES (?, ?, ?, ?)")
        .bind(1, patient)
        .bind(2, studyUid)
        .bind(3, date)
        .bind(4, i % 4 == 3 ? "" : "A" + n)
        .run();
    const RowId study = db.lastInsertRowId();
    db.prepare(
          "INSERT INTO exams (code, accession, patient_id, patient_name, study_date, study_uid, state, clinic, "
          "created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, 'finished', ?, ?, ?)")
        .bind(1, n)
        .bind(2, i % 4 == 3 ? "" : "A" + n)
        .bind(3, "P" + n)
        .bind(4, "Fill^" + n)
        .bind(5, date)
        .bind(6, studyUid)
        .bind(7, clinicOf(i))
        .bind(8, at)
        .bind(9, at)
        .run();
    const RowId exam = db.lastInsertRowId();
    for (int s = 1; s <= 2; ++s) {
      const std::string seriesUid = studyUid + "." + std::to_string(s);
      db.prepare(
            "INSERT INTO series (study_id, exam_id, series_uid, state, arch, directory, instance_count, first_arrival, "
            "last_arrival) VALUES (?, ?, ?, 'complete', ?, 'dicom', 5, ?, ?)")
          .bind(1, study)
          .bind(2, exam)
          .bind(3, seriesUid)
          .bind(4, s == 1 ? "maxillary" : "mandible")
          .bind(5, at)
          .bind(6, at)
          .run();
      const RowId series = db.lastInsertRowId();
      for (int k = 1; k <= 5; ++k)
        db.prepare("INSERT INTO instances (series_id, sop_uid, path, size, received_at) VALUES (?, ?, 'dicom/x.dcm', 1, ?)")
            .bind(1, series)
            .bind(2, seriesUid + "." + std::to_string(k))
            .bind(3, at)
            .run();
    }
    db.prepare(
          "INSERT INTO render_jobs (exam_id, batch_path, state, attempts, created_at, updated_at) "
          "VALUES (?, 'b.render.xml', 'finished', 1, ?, ?)")
        .bind(1, exam)
        .bind(2, at)
        .bind(3, at)
        .run();
    db.prepare("INSERT INTO exam_versions (exam_id, version, job_id, published_at) VALUES (?, 1, ?, ?)")
        .bind(1, exam)
        .bind(2, db.lastInsertRowId())
        .bind(3, at)
        .run();
  }
  db.execute("COMMIT");
}

InstanceArrival arrival(const std::string& series, int k) {
  InstanceArrival a;
  a.patientId = "PNEW";
  a.patientName = "New^Patient";
  a.patientBirthDate = "19900101";
  a.patientSex = "F";
  a.studyUid = "1.2.826.0.1.3680043.10.99.1";
  a.studyDate = "20261222";
  a.studyTime = "101010";
  a.accessionNumber = "ANEW";
  a.studyDescription = "Plaster";
  a.seriesUid = a.studyUid + "." + series;
  a.modality = "CT";
  a.seriesDirectory = "dicom/" + a.studyUid + "/" + a.seriesUid;
  a.sopInstanceUid = a.seriesUid + "." + std::to_string(k);
  a.path = a.seriesDirectory + "/" + std::to_string(k) + ".dcm";
  a.size = 1000;
  a.receivedAt = 1766400000000 + k;
  return a;
}

// The hot path of each daemon, through the index interface. The clinic "probe" and its 20
// exams are the same in both indexes; clinic c00's exams grow with the fill, and only
// look-ups that answer one exam are asked of it.
void workload(SqliteIndex& index) {
  // divitor-scp: two new series of 5 instances each (the durable store asks findInstance first).
  for (const char* series : {"1", "2"}) {
    for (int k = 1; k <= 5; ++k) {
      const InstanceArrival a = arrival(series, k);
      EXPECT_FALSE(index.findInstance(a.sopInstanceUid));
      EXPECT_EQ(index.recordArrival(a, DuplicateAction::Replace).outcome, ArrivalResult::Inserted);
    }
  }
  // The series tracker completes them into a new exam and queues its render.
  const auto stable = index.listStableSeries(1766400000000 + 100);
  ASSERT_EQ(stable.size(), 2u);
  for (const SeriesRecord& s : stable) {
    ASSERT_TRUE(index.claimSeries(s.seriesUid, "node-a", 1766400001000, std::chrono::minutes(5)));
    EXPECT_EQ(index.listSeriesInstances(s.seriesUid).size(), 5u);
    const auto study = index.findStudy(s.studyUid);
    ASSERT_TRUE(study);
    EXPECT_TRUE(index.findPatient(s.patientId));
    const ExamRecord exam = index.upsertExamForStudy(
        {"NEW1", study->accessionNumber, s.patientId, "New^Patient", study->date, study->studyUid}, 1766400001000);
    index.setSeriesArch(s.seriesUid, s.seriesUid.back() == '1' ? batch::Arch::Maxillary : batch::Arch::Mandible);
    index.attachSeriesToExam(s.seriesUid, exam.code);
    EXPECT_TRUE(index.completeSeriesIfUnchanged(s.seriesUid, "series.xml", s.instanceCount, s.lastArrival));
  }
  EXPECT_EQ(index.listExamSeries("NEW1").size(), 2u);
  EXPECT_TRUE(index.findExam("NEW1"));
  index.addRenderJob("NEW1", "spool/pending/NEW1.render.xml", 1766400002000, "", "tracker:key");
  // An exam without accession number: found by patient and study date.
  index.upsertExamForStudy({"NEW2", "", "PNEW2", "New^Two", "20261222", "1.2.826.0.1.3680043.10.99.2"}, 1766400002000);

  // divitor-renderd: the night's count, a claim, a lease, a finish, the requeues.
  EXPECT_EQ(index.listRenderJobs(JobState::Pending).size(), 1u);
  const auto job = index.claimRenderJob("host:1", 1766400003000, std::chrono::minutes(5));
  ASSERT_TRUE(job);
  EXPECT_TRUE(index.renewLease(job->id, "host:1", 1766400004000, std::chrono::minutes(5)));
  EXPECT_EQ(index.requeueExpiredJobs(1766400004000), 0);
  EXPECT_TRUE(index.finishRenderJob(job->id, "host:1", 1766400005000));
  EXPECT_EQ(index.requeueJobsOf("host:2", 1766400005000), 0);
  EXPECT_EQ(index.listExamVersions("NEW1").size(), 1u);

  // The query endpoint: the key, then a clinic's list, its filters, a manifest.
  EXPECT_FALSE(index.findClinicByKeyHash(std::string(64, 'a')));
  const auto probe = [&](auto&& set) {
    ExamQuery q;
    q.clinic = "probe";
    q.limit = 20;
    set(q);
    return index.queryExams(q);
  };
  EXPECT_EQ(probe([](ExamQuery&) {}).total, 20);
  EXPECT_EQ(probe([](ExamQuery& q) { q.offset = 10; }).exams.size(), 10u);
  EXPECT_EQ(probe([](ExamQuery& q) { q.code = "X000003"; }).total, 1);
  EXPECT_EQ(probe([](ExamQuery& q) { q.patientId = "PX000004"; }).total, 1);
  EXPECT_EQ(probe([](ExamQuery& q) { q.patientName = "x00001"; }).total, 10);
  EXPECT_EQ(probe([](ExamQuery& q) {
              q.dateFrom = "20250101";
              q.dateTo = "20250231";
            }).total,
            4);
  EXPECT_EQ(probe([](ExamQuery& q) { q.state = ExamState::Finished; }).total, 20);
  EXPECT_EQ(probe([](ExamQuery& q) {
              q.state = ExamState::Finished;
              q.dateFrom = "20250601";
            }).total,
            10);
  // A big clinic's single exams: by code and by patient.
  ExamQuery big;
  big.clinic = "c00";
  big.patientId = "PF000020";
  EXPECT_EQ(index.queryExams(big).total, 1);
  big.patientId.reset();
  big.code = "F000040";
  EXPECT_EQ(index.queryExams(big).total, 1);
  // The manifest of one exam.
  EXPECT_TRUE(index.findExam("X000005"));
  EXPECT_EQ(index.listExamSeries("X000005").size(), 2u);
  // The lab's first page of everything, and one patient.
  ExamQuery lab;
  lab.limit = 20;
  EXPECT_EQ(index.queryExams(lab).exams.size(), 20u);
  lab.patientId = "PF000021";
  EXPECT_EQ(index.queryExams(lab).total, 1);
}

struct Measured {
  std::map<std::string, SqliteStatementStats> statements;
};

// EXPLAIN QUERY PLAN of a statement, one detail per line.
std::vector<std::string> planOf(sqlite3* db, const std::string& sql) {
  std::vector<std::string> out;
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(db, ("EXPLAIN QUERY PLAN " + sql).c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << "cannot explain " << sql << ": " << sqlite3_errmsg(db);
    return out;
  }
  while (sqlite3_step(stmt) == SQLITE_ROW) out.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(stmt, 3)));
  sqlite3_finalize(stmt);
  return out;
}

Measured measure(const std::filesystem::path& path, long background) {
  // Clinic c00 holds a tenth of the background, so it grows with it; "probe" stays 20 exams.
  fill(path, "F", background, [](long i) { return "c" + padded(i % 10, 2); });
  fill(path, "X", 20, [](long) { return std::string("probe"); });
  Measured run;
  {
    SqliteIndex index(path);
    workload(index);
    for (SqliteStatementStats& s : index.statementStats()) run.statements.emplace(s.sql, std::move(s));
  }
  return run;
}

TEST(IndexScale, HotStatementsSearchAndStayFlatAsTheIndexGrows) {
  testing::TempDir dir("divitor-index-scale");
  constexpr long kSmall = 300, kLarge = 3000;  // exams; x10 instances: 3,000 and 30,000
  const Measured small = measure(dir / "small.sqlite", kSmall);
  const Measured large = measure(dir / "large.sqlite", kLarge);
  ASSERT_EQ(small.statements.size(), large.statements.size());

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2((dir / "large.sqlite").c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  // The tables whose rows grow with the archive: a plan may search them, never scan them.
  const std::vector<std::string> growing = {"instances", "series", "studies", "patients", "exams",
                                            "render_jobs", "exam_versions", "exam_fields", "i", "s", "st",
                                            "p", "e", "j", "r", "o", "v"};
  int checked = 0;
  for (const auto& [sql, big] : large.statements) {
    const bool dml = sql.rfind("SELECT", 0) == 0 || sql.rfind("UPDATE", 0) == 0 || sql.rfind("INSERT", 0) == 0 ||
                     sql.rfind("DELETE", 0) == 0;
    if (big.runs == 0 || !dml) continue;
    const auto it = small.statements.find(sql);
    ASSERT_NE(it, small.statements.end()) << sql;
    const SqliteStatementStats& little = it->second;
    ++checked;
    const double stepsSmall = static_cast<double>(little.vmSteps) / static_cast<double>(little.runs);
    const double stepsLarge = static_cast<double>(big.vmSteps) / static_cast<double>(big.runs);
    std::string plan;
    for (const std::string& line : planOf(db, sql)) plan += "\n    " + line;
    // Ten times the rows: a search costs the same steps, a scan ten times as many.
    EXPECT_LE(stepsLarge, 1.2 * stepsSmall + 20)
        << sql << "\n  steps per run: " << stepsSmall << " at " << kSmall << " exams, " << stepsLarge << " at "
        << kLarge << "; plan:" << plan;
    EXPECT_LE(big.fullScanSteps, little.fullScanSteps + 20) << sql << "\n  plan:" << plan;
    EXPECT_EQ(big.autoIndexes, 0) << sql << "\n  plan:" << plan;
    // Two scans are searches in disguise: a count of a whole table without WHERE (the plan
    // says SCAN; SQLite counts the b-tree's entries instead of stepping through rows), and
    // a scan in an index's order stopped by LIMIT without a sort (the lab's first page).
    // The steps above prove both flat.
    const bool wholeCount = sql.rfind("SELECT count(*) FROM ", 0) == 0 && sql.find(" WHERE ") == std::string::npos;
    const bool orderedLimit = sql.find(" LIMIT ") != std::string::npos && plan.find("TEMP B-TREE") == std::string::npos;
    for (const std::string& line : planOf(db, sql)) {
      for (const std::string& table : growing) {
        // "SCAN t" and "SCAN t USING [COVERING] INDEX x" both visit every row of t.
        const std::string scan = "SCAN " + table;
        const bool scans = line == scan || line.rfind(scan + " ", 0) == 0;
        const bool limited = orderedLimit && line.find(" INDEX ") != std::string::npos;
        EXPECT_FALSE(scans && !wholeCount && !limited) << sql << "\n  plan:" << plan;
      }
    }
  }
  sqlite3_close(db);
  EXPECT_GE(checked, 40) << "the workload ran fewer statements than it should";
}

}  // namespace
}  // namespace divitor::archive
