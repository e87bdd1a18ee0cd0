#pragma once
// The archive index: what the SCP, renderd and the query endpoint need from the
// database, behind an interface (SqliteIndex is the embedded one; PgIndex serves a lab
// with several nodes on one PostgreSQL database; open_index.h picks by the config). Every operation is atomic on its own.
// Errors: Io for database failures, BadInput for violated preconditions named below.
#include <optional>
#include <string>
#include <vector>

#include "core/archive/records.h"

namespace divitor::archive {

// The index schema's version, the same on every backend (sqlite_schema.h, pg_schema.h).
inline constexpr int kSchemaVersion = 6;

enum class DuplicateAction {
  Keep,     // an existing SOP Instance UID is left as it is (outcome Duplicate)
  Replace,  // the existing instance row is updated to the new file (outcome Replaced)
};

struct ArrivalResult {
  enum Outcome { Inserted, Replaced, Duplicate } outcome = Inserted;
  InstanceRecord instance;  // as stored now (for Duplicate: the existing row)
  SeriesRecord series;      // after the arrival (its lastArrival touched unless Duplicate)
  bool seriesCreated = false;
};

class ArchiveIndex {
 public:
  virtual ~ArchiveIndex() = default;

  // The schema version of the database (kSchemaVersion once opened by this build).
  virtual int schemaVersion() = 0;

  // --- instances and series (SCP) ---
  // Upserts patient (by patient ID), study (by UID), series (by UID), adds the instance,
  // sets the series' lastArrival = max(lastArrival, receivedAt), instanceCount, and puts a
  // complete/failed series back to receiving. Precondition: the UIDs are non-empty.
  virtual ArrivalResult recordArrival(const InstanceArrival& arrival, DuplicateAction onDuplicate) = 0;
  virtual std::optional<InstanceRecord> findInstance(const std::string& sopInstanceUid) = 0;
  virtual std::vector<InstanceRecord> listSeriesInstances(const std::string& seriesUid) = 0;
  // Paging through every instance by row id (reconciling the index with the files).
  virtual std::vector<InstanceRecord> listInstances(RowId afterId, int limit) = 0;
  // Removes the instance row (its file is gone); updates the series' count. False if absent.
  virtual bool removeInstance(const std::string& sopInstanceUid) = 0;

  virtual std::optional<SeriesRecord> findSeries(const std::string& seriesUid) = 0;
  virtual std::optional<StudyRecord> findStudy(const std::string& studyUid) = 0;
  virtual std::optional<PatientRecord> findPatient(const std::string& patientId) = 0;
  // lastArrival = max(lastArrival, at). False if the series is unknown.
  virtual bool touchSeries(const std::string& seriesUid, Timestamp at) = 0;
  // Series in state receiving whose lastArrival <= cutoff (= now - stable), oldest first.
  virtual std::vector<SeriesRecord> listStableSeries(Timestamp cutoff) = 0;
  // Several SCP nodes poll one index: a node completes a series only once it holds its
  // claim. True when the series is receiving and unclaimed (or its claim expired before
  // now); the claim is the owner's until now + lease (a node that dies mid-completion
  // loses it). Marking the series complete or failed ends the claim.
  virtual bool claimSeries(const std::string& seriesUid, const std::string& owner, Timestamp now,
                           std::chrono::milliseconds lease) = 0;
  virtual void markSeriesComplete(const std::string& seriesUid, const std::string& headerPath) = 0;
  // The series tracker's completion: complete unless an instance arrived since the
  // completion read the series (its instance count or last arrival moved on; on any node).
  // Then its claim ends and it stays receiving, to complete again with it: false.
  // BadInput if no such series.
  virtual bool completeSeriesIfUnchanged(const std::string& seriesUid, const std::string& headerPath,
                                         std::int64_t instancesSeen, Timestamp lastArrivalSeen) = 0;
  virtual void markSeriesFailed(const std::string& seriesUid, const std::string& reason) = 0;
  virtual void setSeriesArch(const std::string& seriesUid, std::optional<batch::Arch> arch) = 0;
  virtual void attachSeriesToExam(const std::string& seriesUid, const std::string& examCode) = 0;
  virtual std::vector<SeriesRecord> listExamSeries(const std::string& examCode) = 0;

  // --- exams ---
  // Finds the exam: with an accession number, the exam of that accession, else one with
  // code == match.code and no accession yet (a receipt registered before the scan);
  // without, the exam of the same patient ID + study date and no accession. Creates it with
  // match.code when none matches. Fills empty patient/study fields; a Registered exam
  // becomes Receiving. Precondition: isValidExamCode(match.code).
  virtual ExamRecord upsertExamForStudy(const ExamMatch& match, Timestamp now) = 0;
  virtual std::optional<ExamRecord> findExam(const std::string& code) = 0;
  virtual void setExamState(const std::string& code, ExamState state, Timestamp now) = 0;
  // Creates the exam (state Registered) when absent; sets its receipt and clinic.
  virtual ExamRecord registerReceipt(const std::string& code, const Receipt& receipt, Timestamp now) = 0;
  // Sets (value non-empty) or removes (value empty) supplementary fields. BadInput if no exam.
  virtual void setExamFields(const std::string& code, const std::map<std::string, std::string>& fields,
                             Timestamp now) = 0;
  virtual ExamPage queryExams(const ExamQuery& query) = 0;

  // --- render jobs (renderd) ---
  // Adds a pending job for the exam; when the exam already has a pending job, that job's
  // batch path is updated instead and its id returned. The exam becomes Queued.
  // reason: why (a re-render's "marks placed by hand"); replaces a pending job's reason.
  // renderKey: what the job renders (the series tracker's: its batch and the arrivals of
  // its series). When a job of the exam with the same non-empty key is pending, running or
  // finished, nothing changes and that job's id is returned: two SCP nodes completing an
  // exam's two series at once queue it once. An empty key never matches.
  virtual RowId addRenderJob(const std::string& examCode, const std::string& batchPath, Timestamp now,
                             const std::string& reason = "", const std::string& renderKey = "") = 0;
  // Atomically takes the oldest pending job with notBefore <= now: running, owner, lease
  // until now + lease, attempts + 1; the exam becomes Rendering. Two callers never get the same job.
  virtual std::optional<RenderJob> claimRenderJob(const std::string& owner, Timestamp now,
                                                  std::chrono::milliseconds lease) = 0;
  // Extends the lease; false when the job is no longer running under this owner.
  virtual bool renewLease(RowId job, const std::string& owner, Timestamp now, std::chrono::milliseconds lease) = 0;
  // Finished (exam Finished); false when the job is no longer running under this owner.
  // attention: what a partial exam lacks ("" when complete), kept on the job and the exam.
  // Records the exam's next version (listExamVersions) with the job's reason.
  virtual bool finishRenderJob(RowId job, const std::string& owner, Timestamp now, const std::string& attention = "") = 0;
  // Every published version of the exam, oldest first.
  virtual std::vector<ExamVersion> listExamVersions(const std::string& examCode) = 0;
  // Records the error; pending again with notBefore = now + backoff * 2^(attempts-1) while
  // attempts <= retries, else failed for good (exam Failed). Returns the new state, or
  // nullopt when the job is no longer running under this owner.
  virtual std::optional<JobState> failRenderJob(RowId job, const std::string& owner, const std::string& error,
                                                Timestamp now, const RetryPolicy& policy) = 0;
  // Running jobs whose lease expired before now go back to pending (their attempt not
  // counted). Returns how many.
  virtual int requeueExpiredJobs(Timestamp now) = 0;
  // Running jobs of this owner go back to pending (a daemon restarting under its name).
  virtual int requeueJobsOf(const std::string& owner, Timestamp now) = 0;
  // --retry EXAM: the exam's latest job, when failed or finished, becomes pending with 0
  // attempts and no backoff (the exam Queued). False: no such job, or it is pending/running.
  virtual bool retryExam(const std::string& examCode, Timestamp now) = 0;
  virtual std::optional<RenderJob> findRenderJob(RowId job) = 0;
  // All jobs (state nullopt) or those in one state, by id.
  virtual std::vector<RenderJob> listRenderJobs(std::optional<JobState> state) = 0;

  // --- clinics and keys (query endpoint) ---
  // Adds the clinic, or gives an existing one a new key hash (un-revoking it).
  virtual ClinicRecord addClinic(const std::string& name, ClinicRole role, const std::string& keyHash,
                                 Timestamp now) = 0;
  virtual bool revokeClinic(const std::string& name, Timestamp now) = 0;
  // Only non-revoked clinics match.
  virtual std::optional<ClinicRecord> findClinicByKeyHash(const std::string& keyHash) = 0;
  virtual std::vector<ClinicRecord> listClinics() = 0;
};

}  // namespace divitor::archive
