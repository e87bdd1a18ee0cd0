#pragma once
// The rows of the archive index as plain data. Times are milliseconds since the Unix
// epoch (UTC), always passed in by the caller so that tests can choose them.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/batch/arch.h"

namespace divitor::archive {

using Timestamp = std::int64_t;  // ms since 1970-01-01 UTC
using RowId = std::int64_t;
Timestamp systemNow();           // the wall clock, for daemons
// The file's last modification, to the millisecond. @throws Io naming the file.
Timestamp fileModifiedAt(const std::filesystem::path& file);
inline Timestamp toTimestamp(std::chrono::milliseconds d) { return d.count(); }

enum class SeriesState { Receiving, Complete, Failed };
enum class ExamState { Registered, Receiving, Queued, Rendering, Finished, Failed };
enum class JobState { Pending, Running, Finished, Failed };
enum class ClinicRole { Clinic, Lab };

const char* seriesStateName(SeriesState s);  // receiving | complete | failed
const char* examStateName(ExamState s);      // registered | receiving | queued | rendering | finished | failed
const char* jobStateName(JobState s);        // pending | running | finished | failed
const char* clinicRoleName(ClinicRole r);    // clinic | lab
std::optional<SeriesState> seriesStateFromName(const std::string& name);
std::optional<ExamState> examStateFromName(const std::string& name);
std::optional<JobState> jobStateFromName(const std::string& name);
std::optional<ClinicRole> clinicRoleFromName(const std::string& name);

// Everything the SCP knows about one received instance: its patient, study, series and
// file. recordArrival() upserts the patient/study/series rows and adds the instance in one
// transaction.
struct InstanceArrival {
  std::string patientId, patientName, patientBirthDate, patientSex;
  std::string studyUid, studyDate, studyTime, accessionNumber, studyDescription;
  std::string seriesUid, modality, seriesDescription, protocolName, bodyPartExamined;
  std::optional<int> seriesNumber;
  std::string seriesDirectory;  // archive/dicom/<study>/<series> (as the caller stores paths)
  std::string sopInstanceUid, sopClassUid, transferSyntaxUid;
  std::string path;             // the stored file
  std::int64_t size = 0;
  std::string fingerprint;      // of the dataset bytes ("xxh3-128:<hex>"), for duplicate detection
  std::string callingAe;
  Timestamp receivedAt = 0;
};

struct InstanceRecord {
  RowId id = 0, seriesId = 0;
  std::string seriesUid, sopInstanceUid, sopClassUid, transferSyntaxUid, path, fingerprint, callingAe;
  std::int64_t size = 0;
  Timestamp receivedAt = 0;
  friend bool operator==(const InstanceRecord&, const InstanceRecord&) = default;
};

struct SeriesRecord {
  RowId id = 0, studyId = 0;
  std::optional<RowId> examId;
  std::string seriesUid, studyUid, patientId, modality, description, protocolName, bodyPartExamined;
  std::optional<int> number;
  SeriesState state = SeriesState::Receiving;
  std::optional<batch::Arch> arch;
  std::string directory, headerPath;  // headerPath: series.xml once complete
  std::string error;                  // why it failed (state failed)
  std::int64_t instanceCount = 0;
  Timestamp firstArrival = 0, lastArrival = 0;
  friend bool operator==(const SeriesRecord&, const SeriesRecord&) = default;
};

struct StudyRecord {
  RowId id = 0, patientId = 0;
  std::string studyUid, date, time, accessionNumber, description;
  friend bool operator==(const StudyRecord&, const StudyRecord&) = default;
};

struct PatientRecord {
  RowId id = 0;
  std::string patientId, name, birthDate, sex;
  friend bool operator==(const PatientRecord&, const PatientRecord&) = default;
};

// What the lab registers for a plaster, before or after its scan.
struct Receipt {
  std::string clinic;  // the exam belongs to this clinic
  std::string patientId, patientName;
  std::string receivedDate, dueDate;  // YYYYMMDD as the lab gives them
  std::string notes;
  friend bool operator==(const Receipt&, const Receipt&) = default;
};

struct ExamRecord {
  RowId id = 0;
  std::string code;             // isValidExamCode
  std::string accessionNumber;  // empty when matched by patient + study date
  std::string patientId, patientName, studyDate, studyUid;
  ExamState state = ExamState::Registered;
  std::optional<std::string> clinic;       // from the receipt; nullopt: only the lab sees it
  std::optional<Receipt> receipt;          // nullopt: none registered yet
  Timestamp receiptAt = 0;                 // when the receipt was registered (0: none)
  std::map<std::string, std::string> supplementary;  // lab's extra fields, name → value
  Timestamp createdAt = 0, updatedAt = 0;
  std::string attention;  // finished but partial: the missing outputs and why ("" otherwise)
  friend bool operator==(const ExamRecord&, const ExamRecord&) = default;
};

// How an arriving study finds its exam: by accession number (then the exam code is the
// caller-derived code), else by patient ID + study date.
struct ExamMatch {
  std::string code;  // used when a new exam is created; isValidExamCode
  std::string accessionNumber, patientId, patientName, studyDate, studyUid;
};

struct ExamQuery {
  std::optional<std::string> code;         // exact
  std::optional<std::string> patientId;    // exact
  std::optional<std::string> patientName;  // case-insensitive (ASCII) substring; % and _ are literal
  std::optional<std::string> dateFrom, dateTo;  // study date YYYYMMDD, inclusive
  std::optional<ExamState> state;
  std::optional<std::string> clinic;       // exact; the query endpoint forces it for clinic keys
  int offset = 0;                          // >= 0
  int limit = 100;                         // 1..100000
};

struct ExamPage {
  std::vector<ExamRecord> exams;  // ordered by study date descending, then code ascending
  std::int64_t total = 0;         // matches without paging
};

struct RenderJob {
  RowId id = 0;
  std::string examCode, batchPath;
  JobState state = JobState::Pending;
  int attempts = 0;               // claims that counted (a requeue after a daemon crash does not)
  std::string leaseOwner;         // empty unless running
  Timestamp leaseExpiry = 0;
  Timestamp notBefore = 0;        // backoff: not claimable before this
  std::string lastError;
  Timestamp createdAt = 0, updatedAt = 0, startedAt = 0, finishedAt = 0;
  std::string attention;  // finished with a partial exam: what it lacks and why
  std::string reason;     // why it was queued ("" for the exam's own batch; a re-render's reason)
  friend bool operator==(const RenderJob&, const RenderJob&) = default;
};

// One published version of an exam (each finished job publishes the next).
struct ExamVersion {
  int version = 0;  // 1, 2, ...
  RowId job = 0;
  std::string reason, attention;
  Timestamp publishedAt = 0;
  friend bool operator==(const ExamVersion&, const ExamVersion&) = default;
};

struct RetryPolicy {
  int retries = 2;                 // retries after the first attempt
  std::chrono::milliseconds backoff{60000};  // first retry delay, doubled for each further one
};

struct ClinicRecord {
  RowId id = 0;
  std::string name;
  ClinicRole role = ClinicRole::Clinic;
  bool revoked = false;
  Timestamp createdAt = 0, revokedAt = 0;
  friend bool operator==(const ClinicRecord&, const ClinicRecord&) = default;
};

}  // namespace divitor::archive
