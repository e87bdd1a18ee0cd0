#pragma once
// The rows of the archive index as both backends read them: the same SELECT column lists
// (the SQL after them differs only in placeholders) and the same readers, over any row
// type with int64/int32/text/optionalInt64/optionalText(column): SQLite's Statement and
// PostgreSQL's PgRow.
#include <string>

#include "core/archive/records.h"
#include "core/error/error.h"

namespace divitor::archive {

inline constexpr const char* kSeriesColumns =
    "SELECT s.id, s.study_id, s.exam_id, s.series_uid, st.study_uid, p.patient_id, s.modality, s.description, "
    "s.protocol_name, s.body_part, s.number, s.state, s.arch, s.directory, s.header_path, s.error, "
    "s.instance_count, s.first_arrival, s.last_arrival "
    "FROM series s JOIN studies st ON st.id = s.study_id JOIN patients p ON p.id = st.patient_id ";

inline constexpr const char* kInstanceColumns =
    "SELECT i.id, i.series_id, s.series_uid, i.sop_uid, i.sop_class, i.transfer_syntax, i.path, i.fingerprint, "
    "i.calling_ae, i.size, i.received_at FROM instances i JOIN series s ON s.id = i.series_id ";

inline constexpr const char* kExamColumns =
    "SELECT e.id, e.code, e.accession, e.patient_id, e.patient_name, e.study_date, e.study_uid, e.state, e.clinic, "
    "e.receipt_at, e.receipt_patient_id, e.receipt_patient_name, e.receipt_received_date, e.receipt_due_date, "
    "e.receipt_notes, e.created_at, e.updated_at, e.attention FROM exams e ";

inline constexpr const char* kJobColumns =
    "SELECT j.id, e.code, j.batch_path, j.state, j.attempts, j.lease_owner, j.lease_expiry, j.not_before, "
    "j.last_error, j.created_at, j.updated_at, j.started_at, j.finished_at, j.attention, j.reason "
    "FROM render_jobs j JOIN exams e ON e.id = j.exam_id ";

inline constexpr const char* kClinicColumns = "SELECT id, name, role, revoked, created_at, revoked_at FROM clinics ";

inline std::string sql(const char* columns, const char* rest) { return std::string(columns) + rest; }

// A state column holding a name this build does not know is a broken row (a newer schema, a
// hand edit), not a state: it stops the read, naming the table and row, instead of passing
// as another state.
template <typename State>
State stateOf(std::optional<State> state, const char* table, std::int64_t id, const std::string& stored) {
  if (!state) throw Error(ErrorKind::Internal, std::string(table) + " row " + std::to_string(id), "unknown state '" + stored + "'");
  return *state;
}

template <typename Row>
SeriesRecord readSeries(const Row& q) {
  SeriesRecord r;
  r.id = q.int64(0);
  r.studyId = q.int64(1);
  r.examId = q.optionalInt64(2);
  r.seriesUid = q.text(3);
  r.studyUid = q.text(4);
  r.patientId = q.text(5);
  r.modality = q.text(6);
  r.description = q.text(7);
  r.protocolName = q.text(8);
  r.bodyPartExamined = q.text(9);
  if (auto n = q.optionalInt64(10)) r.number = static_cast<int>(*n);
  r.state = stateOf(seriesStateFromName(q.text(11)), "series", r.id, q.text(11));
  if (auto arch = q.optionalText(12)) r.arch = batch::archFromName(*arch);
  r.directory = q.text(13);
  r.headerPath = q.text(14);
  r.error = q.text(15);
  r.instanceCount = q.int64(16);
  r.firstArrival = q.int64(17);
  r.lastArrival = q.int64(18);
  return r;
}

template <typename Row>
InstanceRecord readInstance(const Row& q) {
  InstanceRecord r;
  r.id = q.int64(0);
  r.seriesId = q.int64(1);
  r.seriesUid = q.text(2);
  r.sopInstanceUid = q.text(3);
  r.sopClassUid = q.text(4);
  r.transferSyntaxUid = q.text(5);
  r.path = q.text(6);
  r.fingerprint = q.text(7);
  r.callingAe = q.text(8);
  r.size = q.int64(9);
  r.receivedAt = q.int64(10);
  return r;
}

template <typename Row>
ExamRecord readExam(const Row& q) {
  ExamRecord r;
  r.id = q.int64(0);
  r.code = q.text(1);
  r.accessionNumber = q.text(2);
  r.patientId = q.text(3);
  r.patientName = q.text(4);
  r.studyDate = q.text(5);
  r.studyUid = q.text(6);
  r.state = stateOf(examStateFromName(q.text(7)), "exams", r.id, q.text(7));
  r.clinic = q.optionalText(8);
  r.receiptAt = q.int64(9);
  if (r.receiptAt != 0)
    r.receipt = Receipt{r.clinic.value_or(""), q.text(10), q.text(11), q.text(12), q.text(13), q.text(14)};
  r.createdAt = q.int64(15);
  r.updatedAt = q.int64(16);
  r.attention = q.text(17);
  return r;
}

template <typename Row>
RenderJob readJob(const Row& q) {
  RenderJob r;
  r.id = q.int64(0);
  r.examCode = q.text(1);
  r.batchPath = q.text(2);
  r.state = stateOf(jobStateFromName(q.text(3)), "render_jobs", r.id, q.text(3));
  r.attempts = q.int32(4);
  r.leaseOwner = q.text(5);
  r.leaseExpiry = q.int64(6);
  r.notBefore = q.int64(7);
  r.lastError = q.text(8);
  r.createdAt = q.int64(9);
  r.updatedAt = q.int64(10);
  r.startedAt = q.int64(11);
  r.finishedAt = q.int64(12);
  r.attention = q.text(13);
  r.reason = q.text(14);
  return r;
}

template <typename Row>
ClinicRecord readClinic(const Row& q) {
  ClinicRecord r;
  r.id = q.int64(0);
  r.name = q.text(1);
  r.role = clinicRoleFromName(q.text(2)).value_or(ClinicRole::Clinic);
  r.revoked = q.int64(3) != 0;
  r.createdAt = q.int64(4);
  r.revokedAt = q.int64(5);
  return r;
}

}  // namespace divitor::archive
