#pragma once
// The embedded archive index: one SQLite file in WAL mode with a busy timeout, foreign
// keys on, a versioned schema migrated at open, prepared statements only.
// Thread-safety: one SqliteIndex is one connection guarded by a mutex, safe to share
// between threads; open several (one per thread or process) for readers in parallel —
// WAL lets them read while one writes.
#include <chrono>
#include <filesystem>
#include <memory>

#include "core/archive/archive_index.h"
#include "core/archive/sqlite_connection.h"

namespace divitor::archive {

struct SqliteOptions {
  bool fullSync = false;  // synchronous=FULL (fsync each commit) instead of NORMAL
  std::chrono::milliseconds busyTimeout{10000};
  int migrateTo = kSchemaVersion;  // tests build older schemas; 1..kSchemaVersion
};

class SqliteIndex final : public ArchiveIndex {
 public:
  // Creates the file when absent and migrates it to options.migrateTo, each step in one
  // transaction. Throws Io when it cannot open, BadInput when the file is not an index or
  // its schema is newer than this build knows.
  explicit SqliteIndex(const std::filesystem::path& path, const SqliteOptions& options = {});
  ~SqliteIndex() override;
  SqliteIndex(const SqliteIndex&) = delete;
  SqliteIndex& operator=(const SqliteIndex&) = delete;

  int schemaVersion() override;
  // The costs of every statement this connection has prepared (diagnostics and tests: a
  // hot statement whose steps per run grow with the index scans where it should search).
  std::vector<SqliteStatementStats> statementStats();

  ArrivalResult recordArrival(const InstanceArrival& arrival, DuplicateAction onDuplicate) override;
  std::optional<InstanceRecord> findInstance(const std::string& sopInstanceUid) override;
  std::vector<InstanceRecord> listSeriesInstances(const std::string& seriesUid) override;
  std::vector<InstanceRecord> listInstances(RowId afterId, int limit) override;
  bool removeInstance(const std::string& sopInstanceUid) override;
  std::optional<SeriesRecord> findSeries(const std::string& seriesUid) override;
  std::optional<StudyRecord> findStudy(const std::string& studyUid) override;
  std::optional<PatientRecord> findPatient(const std::string& patientId) override;
  bool touchSeries(const std::string& seriesUid, Timestamp at) override;
  std::vector<SeriesRecord> listStableSeries(Timestamp cutoff) override;
  bool claimSeries(const std::string& seriesUid, const std::string& owner, Timestamp now,
                   std::chrono::milliseconds lease) override;
  void markSeriesComplete(const std::string& seriesUid, const std::string& headerPath) override;
  bool completeSeriesIfUnchanged(const std::string& seriesUid, const std::string& headerPath, std::int64_t instancesSeen,
                                 Timestamp lastArrivalSeen) override;
  void markSeriesFailed(const std::string& seriesUid, const std::string& reason) override;
  void setSeriesArch(const std::string& seriesUid, std::optional<batch::Arch> arch) override;
  void attachSeriesToExam(const std::string& seriesUid, const std::string& examCode) override;
  std::vector<SeriesRecord> listExamSeries(const std::string& examCode) override;

  ExamRecord upsertExamForStudy(const ExamMatch& match, Timestamp now) override;
  std::optional<ExamRecord> findExam(const std::string& code) override;
  void setExamState(const std::string& code, ExamState state, Timestamp now) override;
  ExamRecord registerReceipt(const std::string& code, const Receipt& receipt, Timestamp now) override;
  void setExamFields(const std::string& code, const std::map<std::string, std::string>& fields,
                     Timestamp now) override;
  ExamPage queryExams(const ExamQuery& query) override;

  RowId addRenderJob(const std::string& examCode, const std::string& batchPath, Timestamp now,
                     const std::string& reason = "", const std::string& renderKey = "") override;
  std::optional<RenderJob> claimRenderJob(const std::string& owner, Timestamp now,
                                          std::chrono::milliseconds lease) override;
  bool renewLease(RowId job, const std::string& owner, Timestamp now, std::chrono::milliseconds lease) override;
  bool finishRenderJob(RowId job, const std::string& owner, Timestamp now, const std::string& attention = "") override;
  std::vector<ExamVersion> listExamVersions(const std::string& examCode) override;
  std::optional<JobState> failRenderJob(RowId job, const std::string& owner, const std::string& error, Timestamp now,
                                        const RetryPolicy& policy) override;
  int requeueExpiredJobs(Timestamp now) override;
  int requeueJobsOf(const std::string& owner, Timestamp now) override;
  bool retryExam(const std::string& examCode, Timestamp now) override;
  std::optional<RenderJob> findRenderJob(RowId job) override;
  std::vector<RenderJob> listRenderJobs(std::optional<JobState> state) override;

  ClinicRecord addClinic(const std::string& name, ClinicRole role, const std::string& keyHash, Timestamp now) override;
  bool revokeClinic(const std::string& name, Timestamp now) override;
  std::optional<ClinicRecord> findClinicByKeyHash(const std::string& keyHash) override;
  std::vector<ClinicRecord> listClinics() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace divitor::archive
