#include "core/archive/sqlite_index.h"

#include <algorithm>
#include <limits>
#include <mutex>

#include "core/archive/index_rows.h"
#include "core/archive/index_rules.h"
#include "core/archive/sqlite_connection.h"
#include "core/archive/sqlite_schema.h"
#include "core/error/error.h"
#include "core/vocabulary/plain_text.h"

namespace divitor::archive {

struct SqliteIndex::Impl {
  std::mutex mutex;
  SqliteConnection db;
  Impl(const std::filesystem::path& path, const SqliteOptions& options)
      : db(path, static_cast<int>(options.busyTimeout.count())) {}

  // ---- helpers; the caller holds the mutex ----

  std::optional<SeriesRecord> series(const std::string& uid) {
    Statement q = db.prepare(sql(kSeriesColumns, "WHERE s.series_uid = ?"));
    q.bind(1, uid);
    if (!q.step()) return std::nullopt;
    return readSeries(q);
  }

  std::optional<InstanceRecord> instance(const std::string& sopUid) {
    Statement q = db.prepare(sql(kInstanceColumns, "WHERE i.sop_uid = ?"));
    q.bind(1, sopUid);
    if (!q.step()) return std::nullopt;
    return readInstance(q);
  }

  std::optional<RowId> examId(const std::string& code) {
    Statement q = db.prepare("SELECT id FROM exams WHERE code = ?");
    q.bind(1, code);
    if (!q.step()) return std::nullopt;
    return q.int64(0);
  }

  RowId requireExamId(const std::string& code) {
    auto id = examId(code);
    if (!id) throwBadInput("exam " + code, "no such exam in the index");
    return *id;
  }

  std::map<std::string, std::string> examFields(RowId id) {
    std::map<std::string, std::string> fields;
    Statement q = db.prepare("SELECT name, value FROM exam_fields WHERE exam_id = ?");
    q.bind(1, id);
    while (q.step()) fields.emplace(q.text(0), q.text(1));
    return fields;
  }

  std::optional<ExamRecord> exam(const char* where, const auto& key) {
    Statement q = db.prepare(sql(kExamColumns, where));
    q.bind(1, key);
    if (!q.step()) return std::nullopt;
    ExamRecord r = readExam(q);
    r.supplementary = examFields(r.id);
    return r;
  }

  std::optional<RenderJob> job(RowId id) {
    Statement q = db.prepare(sql(kJobColumns, "WHERE j.id = ?"));
    q.bind(1, id);
    if (!q.step()) return std::nullopt;
    return readJob(q);
  }

  // Any new state but a finish clears the attention of the previous render.
  void setExamStateById(RowId id, ExamState state, Timestamp now, const std::string& attention = "") {
    db.prepare("UPDATE exams SET state = ?, updated_at = ?, attention = ? WHERE id = ?")
        .bind(1, examStateName(state))
        .bind(2, now)
        .bind(3, attention)
        .bind(4, id)
        .run();
  }

  void updateSeriesCount(RowId seriesId) {
    db.prepare("UPDATE series SET instance_count = (SELECT count(*) FROM instances WHERE series_id = ?1) WHERE id = ?1")
        .bind(1, seriesId)
        .run();
  }

  // The common arrival (patient and study already known, nothing to fill in) only reads:
  // an upsert would rewrite their pages into the WAL for every instance.
  std::optional<RowId> knownPatient(const InstanceArrival& a) {
    Statement q = db.prepare(
        "SELECT id FROM patients WHERE patient_id = ?1 AND (name != '' OR ?2 = '') AND "
        "(birth_date != '' OR ?3 = '') AND (sex != '' OR ?4 = '')");
    q.bind(1, a.patientId).bind(2, a.patientName).bind(3, a.patientBirthDate).bind(4, a.patientSex);
    if (!q.step()) return std::nullopt;
    return q.int64(0);
  }

  std::optional<RowId> knownStudy(const InstanceArrival& a) {
    Statement q = db.prepare(
        "SELECT id FROM studies WHERE study_uid = ?1 AND (date != '' OR ?2 = '') AND (time != '' OR ?3 = '') AND "
        "(accession != '' OR ?4 = '') AND (description != '' OR ?5 = '')");
    q.bind(1, a.studyUid).bind(2, a.studyDate).bind(3, a.studyTime).bind(4, a.accessionNumber).bind(5, a.studyDescription);
    if (!q.step()) return std::nullopt;
    return q.int64(0);
  }

  RowId upsertPatient(const InstanceArrival& a) {
    if (auto known = knownPatient(a)) return *known;
    Statement q = db.prepare(
        "INSERT INTO patients (patient_id, name, birth_date, sex) VALUES (?, ?, ?, ?) "
        "ON CONFLICT (patient_id) DO UPDATE SET "
        "name = CASE WHEN name = '' THEN excluded.name ELSE name END, "
        "birth_date = CASE WHEN birth_date = '' THEN excluded.birth_date ELSE birth_date END, "
        "sex = CASE WHEN sex = '' THEN excluded.sex ELSE sex END RETURNING id");
    q.bind(1, a.patientId).bind(2, a.patientName).bind(3, a.patientBirthDate).bind(4, a.patientSex);
    if (!q.step()) db.fail("patient upsert returned no row");
    return q.int64(0);
  }

  RowId upsertStudy(const InstanceArrival& a, RowId patient) {
    if (auto known = knownStudy(a)) return *known;
    Statement q = db.prepare(
        "INSERT INTO studies (patient_id, study_uid, date, time, accession, description) VALUES (?, ?, ?, ?, ?, ?) "
        "ON CONFLICT (study_uid) DO UPDATE SET "
        "date = CASE WHEN date = '' THEN excluded.date ELSE date END, "
        "time = CASE WHEN time = '' THEN excluded.time ELSE time END, "
        "accession = CASE WHEN accession = '' THEN excluded.accession ELSE accession END, "
        "description = CASE WHEN description = '' THEN excluded.description ELSE description END RETURNING id");
    q.bind(1, patient).bind(2, a.studyUid).bind(3, a.studyDate).bind(4, a.studyTime);
    q.bind(5, a.accessionNumber).bind(6, a.studyDescription);
    if (!q.step()) db.fail("study upsert returned no row");
    return q.int64(0);
  }

  // The series row; created (receiving, no instances) when absent.
  std::pair<RowId, bool> ensureSeries(const InstanceArrival& a, RowId study) {
    {
      Statement q = db.prepare("SELECT id FROM series WHERE series_uid = ?");
      q.bind(1, a.seriesUid);
      if (q.step()) return {q.int64(0), false};
    }
    db.prepare(
          "INSERT INTO series (study_id, series_uid, modality, description, protocol_name, body_part, number, state, "
          "directory, first_arrival, last_arrival) VALUES (?, ?, ?, ?, ?, ?, ?, 'receiving', ?, ?, ?)")
        .bind(1, study)
        .bind(2, a.seriesUid)
        .bind(3, a.modality)
        .bind(4, a.seriesDescription)
        .bind(5, a.protocolName)
        .bind(6, a.bodyPartExamined)
        .bind(7, a.seriesNumber)
        .bind(8, a.seriesDirectory)
        .bind(9, a.receivedAt)
        .bind(10, a.receivedAt)
        .run();
    return {db.lastInsertRowId(), true};
  }

  void bindInstance(Statement& q, const InstanceArrival& a, RowId seriesId) {
    q.bind(1, seriesId).bind(2, a.sopInstanceUid).bind(3, a.sopClassUid).bind(4, a.transferSyntaxUid);
    q.bind(5, a.path).bind(6, a.size).bind(7, a.fingerprint).bind(8, a.callingAe).bind(9, a.receivedAt);
  }

  // Pending again: the lease is dropped and the interrupted attempt does not count.
  int requeue(const char* condition, const auto& key, Timestamp now) {
    Transaction tx(db);
    db.prepare(std::string("UPDATE exams SET state = 'queued', updated_at = ?2 WHERE id IN "
                           "(SELECT exam_id FROM render_jobs WHERE state = 'running' AND ") +
               condition + ")")
        .bind(1, key)
        .bind(2, now)
        .run();
    Statement q = db.prepare(std::string("UPDATE render_jobs SET state = 'pending', lease_owner = '', lease_expiry = 0, "
                                         "attempts = max(attempts - 1, 0), updated_at = ?2 WHERE state = 'running' AND ") +
                             condition);
    q.bind(1, key).bind(2, now).run();
    const int n = q.changes();
    tx.commit();
    return n;
  }
};

SqliteIndex::SqliteIndex(const std::filesystem::path& path, const SqliteOptions& options)
    : impl_(std::make_unique<Impl>(path, options)) {
  if (options.migrateTo < 1 || options.migrateTo > kSchemaVersion)
    throwUsage("SqliteIndex: migrateTo must be 1.." + std::to_string(kSchemaVersion));
  static_assert(kSchemaVersion >= 1);
  SqliteConnection& db = impl_->db;
  // WAL lets readers run beside the one writer; foreign keys are per connection.
  db.switchToWal();
  db.execute(options.fullSync ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = NORMAL");
  db.execute("PRAGMA foreign_keys = ON");
  if (latestSchemaVersion() != kSchemaVersion) throwBadInput(path.string(), "schema steps and kSchemaVersion disagree");
  migrateSchema(db, options.migrateTo);
}

SqliteIndex::~SqliteIndex() = default;

int SqliteIndex::schemaVersion() {
  std::lock_guard lock(impl_->mutex);
  return readSchemaVersion(impl_->db);
}

std::vector<SqliteStatementStats> SqliteIndex::statementStats() {
  std::lock_guard lock(impl_->mutex);
  return impl_->db.statementStats();
}

// ---------------------------------------------------------------- instances, series

ArrivalResult SqliteIndex::recordArrival(const InstanceArrival& a, DuplicateAction onDuplicate) {
  if (a.sopInstanceUid.empty() || a.seriesUid.empty() || a.studyUid.empty())
    throwBadInput("instance " + a.sopInstanceUid, "SOP Instance, Series and Study UIDs are required");
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  Transaction tx(m.db);
  ArrivalResult result;
  const RowId patient = m.upsertPatient(a);
  const RowId study = m.upsertStudy(a, patient);
  const auto [seriesId, created] = m.ensureSeries(a, study);
  result.seriesCreated = created;
  if (auto existing = m.instance(a.sopInstanceUid)) {
    if (onDuplicate == DuplicateAction::Keep) {
      result.outcome = ArrivalResult::Duplicate;
      result.instance = *existing;
      result.series = *m.series(existing->seriesUid);
      return result;  // rolled back: no empty series or study is left for a duplicate
    }
    Statement q = m.db.prepare(
        "UPDATE instances SET series_id = ?1, sop_class = ?3, transfer_syntax = ?4, path = ?5, size = ?6, "
        "fingerprint = ?7, calling_ae = ?8, received_at = ?9 WHERE sop_uid = ?2");
    m.bindInstance(q, a, seriesId);
    q.run();
    if (existing->seriesId != seriesId) m.updateSeriesCount(existing->seriesId);
    result.outcome = ArrivalResult::Replaced;
  } else {
    Statement q = m.db.prepare(
        "INSERT INTO instances (series_id, sop_uid, sop_class, transfer_syntax, path, size, fingerprint, calling_ae, "
        "received_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    m.bindInstance(q, a, seriesId);
    q.run();
    result.outcome = ArrivalResult::Inserted;
  }
  // The common case (a new instance) counts up; a replacement recounts.
  m.db.prepare(
        "UPDATE series SET last_arrival = max(last_arrival, ?1), state = 'receiving', error = '', "
        "instance_count = CASE WHEN ?3 THEN instance_count + 1 "
        "ELSE (SELECT count(*) FROM instances WHERE series_id = ?2) END WHERE id = ?2")
      .bind(1, a.receivedAt)
      .bind(2, seriesId)
      .bind(3, result.outcome == ArrivalResult::Inserted ? 1 : 0)
      .run();
  result.instance = *m.instance(a.sopInstanceUid);
  result.series = *m.series(a.seriesUid);
  tx.commit();
  return result;
}

std::optional<InstanceRecord> SqliteIndex::findInstance(const std::string& sopInstanceUid) {
  std::lock_guard lock(impl_->mutex);
  return impl_->instance(sopInstanceUid);
}

std::vector<InstanceRecord> SqliteIndex::listSeriesInstances(const std::string& seriesUid) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(sql(kInstanceColumns, "WHERE s.series_uid = ? ORDER BY i.id"));
  q.bind(1, seriesUid);
  std::vector<InstanceRecord> out;
  while (q.step()) out.push_back(readInstance(q));
  return out;
}

std::vector<InstanceRecord> SqliteIndex::listInstances(RowId afterId, int limit) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(sql(kInstanceColumns, "WHERE i.id > ? ORDER BY i.id LIMIT ?"));
  q.bind(1, afterId).bind(2, std::max(limit, 0));
  std::vector<InstanceRecord> out;
  while (q.step()) out.push_back(readInstance(q));
  return out;
}

bool SqliteIndex::removeInstance(const std::string& sopInstanceUid) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  Transaction tx(m.db);
  const auto existing = m.instance(sopInstanceUid);
  if (!existing) return false;
  m.db.prepare("DELETE FROM instances WHERE sop_uid = ?").bind(1, sopInstanceUid).run();
  m.updateSeriesCount(existing->seriesId);
  tx.commit();
  return true;
}

std::optional<SeriesRecord> SqliteIndex::findSeries(const std::string& seriesUid) {
  std::lock_guard lock(impl_->mutex);
  return impl_->series(seriesUid);
}

std::optional<StudyRecord> SqliteIndex::findStudy(const std::string& studyUid) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(
      "SELECT id, patient_id, study_uid, date, time, accession, description FROM studies WHERE study_uid = ?");
  q.bind(1, studyUid);
  if (!q.step()) return std::nullopt;
  return StudyRecord{q.int64(0), q.int64(1), q.text(2), q.text(3), q.text(4), q.text(5), q.text(6)};
}

std::optional<PatientRecord> SqliteIndex::findPatient(const std::string& patientId) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare("SELECT id, patient_id, name, birth_date, sex FROM patients WHERE patient_id = ?");
  q.bind(1, patientId);
  if (!q.step()) return std::nullopt;
  return PatientRecord{q.int64(0), q.text(1), q.text(2), q.text(3), q.text(4)};
}

bool SqliteIndex::touchSeries(const std::string& seriesUid, Timestamp at) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare("UPDATE series SET last_arrival = max(last_arrival, ?) WHERE series_uid = ?");
  q.bind(1, at).bind(2, seriesUid).run();
  return q.changes() == 1;
}

std::vector<SeriesRecord> SqliteIndex::listStableSeries(Timestamp cutoff) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(
      sql(kSeriesColumns, "WHERE s.state = 'receiving' AND s.last_arrival <= ? ORDER BY s.last_arrival, s.id"));
  q.bind(1, cutoff);
  std::vector<SeriesRecord> out;
  while (q.step()) out.push_back(readSeries(q));
  return out;
}

bool SqliteIndex::claimSeries(const std::string& seriesUid, const std::string& owner, Timestamp now,
                              std::chrono::milliseconds lease) {
  if (owner.empty()) throwBadInput("series " + seriesUid, "a claim needs an owner name");
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(
      "UPDATE series SET claim_owner = ?, claim_until = ? WHERE series_uid = ? AND state = 'receiving' AND claim_until < ?");
  q.bind(1, owner).bind(2, now + lease.count()).bind(3, seriesUid).bind(4, now).run();
  return q.changes() == 1;
}

void SqliteIndex::markSeriesComplete(const std::string& seriesUid, const std::string& headerPath) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(
      "UPDATE series SET state = 'complete', header_path = ?, error = '', claim_owner = '', claim_until = 0 "
      "WHERE series_uid = ?");
  q.bind(1, headerPath).bind(2, seriesUid).run();
  if (q.changes() != 1) throwBadInput("series " + seriesUid, "no such series in the index");
}

bool SqliteIndex::completeSeriesIfUnchanged(const std::string& seriesUid, const std::string& headerPath,
                                            std::int64_t instancesSeen, Timestamp lastArrivalSeen) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(
      "UPDATE series SET state = 'complete', header_path = ?, error = '', claim_owner = '', claim_until = 0 "
      "WHERE series_uid = ? AND instance_count = ? AND last_arrival <= ?");
  q.bind(1, headerPath).bind(2, seriesUid).bind(3, instancesSeen).bind(4, lastArrivalSeen).run();
  if (q.changes() == 1) return true;
  Statement release = impl_->db.prepare("UPDATE series SET claim_owner = '', claim_until = 0 WHERE series_uid = ?");
  release.bind(1, seriesUid).run();
  if (release.changes() != 1) throwBadInput("series " + seriesUid, "no such series in the index");
  return false;
}

void SqliteIndex::markSeriesFailed(const std::string& seriesUid, const std::string& reason) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(
      "UPDATE series SET state = 'failed', error = ?, claim_owner = '', claim_until = 0 WHERE series_uid = ?");
  q.bind(1, clip(reason)).bind(2, seriesUid).run();
  if (q.changes() != 1) throwBadInput("series " + seriesUid, "no such series in the index");
}

void SqliteIndex::setSeriesArch(const std::string& seriesUid, std::optional<batch::Arch> arch) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare("UPDATE series SET arch = ? WHERE series_uid = ?");
  if (arch)
    q.bind(1, batch::archName(*arch));
  else
    q.bind(1, std::nullopt);
  q.bind(2, seriesUid).run();
  if (q.changes() != 1) throwBadInput("series " + seriesUid, "no such series in the index");
}

void SqliteIndex::attachSeriesToExam(const std::string& seriesUid, const std::string& examCode) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  Transaction tx(m.db);
  const RowId exam = m.requireExamId(examCode);
  Statement q = m.db.prepare("UPDATE series SET exam_id = ? WHERE series_uid = ?");
  q.bind(1, exam).bind(2, seriesUid).run();
  if (q.changes() != 1) throwBadInput("series " + seriesUid, "no such series in the index");
  tx.commit();
}

std::vector<SeriesRecord> SqliteIndex::listExamSeries(const std::string& examCode) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(
      sql(kSeriesColumns, "WHERE s.exam_id = (SELECT id FROM exams WHERE code = ?) ORDER BY s.first_arrival, s.id"));
  q.bind(1, examCode);
  std::vector<SeriesRecord> out;
  while (q.step()) out.push_back(readSeries(q));
  return out;
}

// ---------------------------------------------------------------- exams

ExamRecord SqliteIndex::upsertExamForStudy(const ExamMatch& match, Timestamp now) {
  requireExamCode(match.code);
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  Transaction tx(m.db);
  std::optional<RowId> found;
  auto first = [&](const std::string& query, auto&&... keys) {
    Statement q = m.db.prepare(query);
    int i = 0;
    (q.bind(++i, keys), ...);
    if (q.step()) found = q.int64(0);
  };
  if (!match.accessionNumber.empty()) {
    first("SELECT id FROM exams WHERE accession = ? ORDER BY id LIMIT 1", match.accessionNumber);
    if (!found) first("SELECT id FROM exams WHERE code = ? AND accession = ''", match.code);
  } else {
    first("SELECT id FROM exams WHERE accession = '' AND patient_id = ? AND study_date = ? AND study_uid <> '' "
          "ORDER BY id DESC LIMIT 1",
          match.patientId, match.studyDate);
  }
  if (found) {
    m.db.prepare(
          "UPDATE exams SET "
          "accession = CASE WHEN accession = '' THEN ?2 ELSE accession END, "
          "patient_id = CASE WHEN patient_id = '' THEN ?3 ELSE patient_id END, "
          "patient_name = CASE WHEN patient_name = '' THEN ?4 ELSE patient_name END, "
          "study_date = CASE WHEN study_date = '' THEN ?5 ELSE study_date END, "
          "study_uid = CASE WHEN study_uid = '' THEN ?6 ELSE study_uid END, "
          "state = CASE WHEN state = 'registered' THEN 'receiving' ELSE state END, "
          "updated_at = ?7 WHERE id = ?1")
        .bind(1, *found)
        .bind(2, match.accessionNumber)
        .bind(3, match.patientId)
        .bind(4, match.patientName)
        .bind(5, match.studyDate)
        .bind(6, match.studyUid)
        .bind(7, now)
        .run();
  } else {
    if (m.examId(match.code))
      throwBadInput("exam " + match.code, "the exam code is already used by another study");
    m.db.prepare(
          "INSERT INTO exams (code, accession, patient_id, patient_name, study_date, study_uid, state, created_at, "
          "updated_at) VALUES (?, ?, ?, ?, ?, ?, 'receiving', ?, ?)")
        .bind(1, match.code)
        .bind(2, match.accessionNumber)
        .bind(3, match.patientId)
        .bind(4, match.patientName)
        .bind(5, match.studyDate)
        .bind(6, match.studyUid)
        .bind(7, now)
        .bind(8, now)
        .run();
    found = m.db.lastInsertRowId();
  }
  ExamRecord result = *m.exam("WHERE e.id = ?", *found);
  tx.commit();
  return result;
}

std::optional<ExamRecord> SqliteIndex::findExam(const std::string& code) {
  std::lock_guard lock(impl_->mutex);
  Transaction tx(impl_->db, false);  // one snapshot for the exam and its fields
  auto result = impl_->exam("WHERE e.code = ?", code);
  tx.commit();
  return result;
}

void SqliteIndex::setExamState(const std::string& code, ExamState state, Timestamp now) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare("UPDATE exams SET state = ?, updated_at = ? WHERE code = ?");
  q.bind(1, examStateName(state)).bind(2, now).bind(3, code).run();
  if (q.changes() != 1) throwBadInput("exam " + code, "no such exam in the index");
}

ExamRecord SqliteIndex::registerReceipt(const std::string& code, const Receipt& r, Timestamp now) {
  requireExamCode(code);
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  Transaction tx(m.db);
  m.db.prepare(
        "INSERT INTO exams (code, state, created_at, updated_at) VALUES (?1, 'registered', ?2, ?2) "
        "ON CONFLICT (code) DO NOTHING")
      .bind(1, code)
      .bind(2, now)
      .run();
  Statement q = m.db.prepare(
      "UPDATE exams SET clinic = ?2, receipt_at = ?3, receipt_patient_id = ?4, receipt_patient_name = ?5, "
      "receipt_received_date = ?6, receipt_due_date = ?7, receipt_notes = ?8, "
      "patient_id = CASE WHEN patient_id = '' THEN ?4 ELSE patient_id END, "
      "patient_name = CASE WHEN patient_name = '' THEN ?5 ELSE patient_name END, updated_at = ?3 WHERE code = ?1");
  q.bind(1, code);
  if (r.clinic.empty())
    q.bind(2, std::nullopt);
  else
    q.bind(2, r.clinic);
  q.bind(3, now).bind(4, r.patientId).bind(5, r.patientName).bind(6, r.receivedDate).bind(7, r.dueDate);
  q.bind(8, r.notes).run();
  ExamRecord result = *m.exam("WHERE e.code = ?", code);
  tx.commit();
  return result;
}

void SqliteIndex::setExamFields(const std::string& code, const std::map<std::string, std::string>& fields,
                                Timestamp now) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  Transaction tx(m.db);
  const RowId exam = m.requireExamId(code);
  for (const auto& [name, value] : fields) {
    if (name.empty() || !vocabulary::isPlainText(name, 128)) throwBadInput("exam " + code, "field name must be 1..128 characters without controls");
    if (value.empty()) {
      m.db.prepare("DELETE FROM exam_fields WHERE exam_id = ? AND name = ?").bind(1, exam).bind(2, name).run();
    } else {
      m.db.prepare(
            "INSERT INTO exam_fields (exam_id, name, value) VALUES (?, ?, ?) "
            "ON CONFLICT (exam_id, name) DO UPDATE SET value = excluded.value")
          .bind(1, exam)
          .bind(2, name)
          .bind(3, value)
          .run();
    }
  }
  m.db.prepare("UPDATE exams SET updated_at = ? WHERE id = ?").bind(1, now).bind(2, exam).run();
  tx.commit();
}

ExamPage SqliteIndex::queryExams(const ExamQuery& query) {
  if (query.offset < 0) throwBadInput("exam query", "offset must be >= 0");
  if (query.limit < 1 || query.limit > 100000) throwBadInput("exam query", "limit must be 1..100000");
  // The WHERE clause is assembled from fixed fragments (one per filter present); values
  // only travel through binds, and each shape is prepared once and cached.
  // Without any filter there is no WHERE at all: SQLite then counts the exams from the
  // b-tree (0.02 ms at 10^5 exams) instead of stepping through every row (1.7 ms).
  std::string where;
  std::vector<std::string> values;
  auto filter = [&](const std::optional<std::string>& value, const char* fragment) {
    if (!value) return;
    where += where.empty() ? "WHERE " : " AND ";
    where += fragment;
    values.push_back(*value);
  };
  filter(query.code, "e.code = ?");
  filter(query.patientId, "e.patient_id = ?");
  if (query.patientName) {
    filter(likeSubstringPattern(*query.patientName), "e.patient_name LIKE ? ESCAPE '\\'");
  }
  filter(query.dateFrom, "e.study_date >= ?");
  if (query.dateTo) filter(query.dateTo, "e.study_date <> '' AND e.study_date <= ?");
  if (query.state) filter(std::string(examStateName(*query.state)), "e.state = ?");
  filter(query.clinic, "e.clinic = ?");

  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  Transaction tx(m.db, false);  // the count and the page from one snapshot
  ExamPage page;
  {
    Statement count = m.db.prepare("SELECT count(*) FROM exams e " + where);
    for (std::size_t i = 0; i < values.size(); ++i) count.bind(static_cast<int>(i + 1), values[i]);
    count.step();
    page.total = count.int64(0);
  }
  {
    Statement q = m.db.prepare(std::string(kExamColumns) + where + " ORDER BY e.study_date DESC, e.code ASC LIMIT ? OFFSET ?");
    int i = 0;
    for (const std::string& v : values) q.bind(++i, v);
    q.bind(i + 1, query.limit).bind(i + 2, query.offset);
    while (q.step()) page.exams.push_back(readExam(q));
  }
  for (ExamRecord& e : page.exams) e.supplementary = m.examFields(e.id);
  tx.commit();
  return page;
}

// ---------------------------------------------------------------- render jobs

RowId SqliteIndex::addRenderJob(const std::string& examCode, const std::string& batchPath, Timestamp now,
                                const std::string& reason, const std::string& renderKey) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  Transaction tx(m.db);
  const RowId exam = m.requireExamId(examCode);
  if (!renderKey.empty()) {
    Statement same = m.db.prepare(
        "SELECT id FROM render_jobs WHERE exam_id = ? AND render_key = ? AND state IN ('pending','running','finished') "
        "ORDER BY id DESC LIMIT 1");
    same.bind(1, exam).bind(2, renderKey);
    if (same.step()) {
      const RowId existing = same.int64(0);
      tx.commit();
      return existing;
    }
  }
  RowId job = 0;
  {
    Statement q = m.db.prepare("SELECT id FROM render_jobs WHERE exam_id = ? AND state = 'pending' ORDER BY id LIMIT 1");
    q.bind(1, exam);
    if (q.step()) job = q.int64(0);
  }
  if (job != 0) {
    m.db.prepare("UPDATE render_jobs SET batch_path = ?, updated_at = ?, reason = ?, render_key = ? WHERE id = ?")
        .bind(1, batchPath)
        .bind(2, now)
        .bind(3, reason)
        .bind(4, renderKey)
        .bind(5, job)
        .run();
  } else {
    m.db.prepare(
          "INSERT INTO render_jobs (exam_id, batch_path, state, created_at, updated_at, reason, render_key) "
          "VALUES (?, ?, 'pending', ?, ?, ?, ?)")
        .bind(1, exam)
        .bind(2, batchPath)
        .bind(3, now)
        .bind(4, now)
        .bind(5, reason)
        .bind(6, renderKey)
        .run();
    job = m.db.lastInsertRowId();
  }
  m.setExamStateById(exam, ExamState::Queued, now);
  tx.commit();
  return job;
}

std::optional<RenderJob> SqliteIndex::claimRenderJob(const std::string& owner, Timestamp now,
                                                     std::chrono::milliseconds lease) {
  if (owner.empty()) throwBadInput("render job", "a claim needs an owner name");
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  // BEGIN IMMEDIATE holds the write lock from the SELECT to the UPDATE: another process
  // claiming at the same moment waits, then sees the job running.
  Transaction tx(m.db);
  RowId job = 0;
  RowId exam = 0;
  {
    Statement q = m.db.prepare(
        "SELECT j.id, j.exam_id FROM render_jobs j WHERE j.state = 'pending' AND j.not_before <= ? "
        "AND NOT EXISTS (SELECT 1 FROM render_jobs r WHERE r.exam_id = j.exam_id AND r.state = 'running') "
        "ORDER BY j.id LIMIT 1");
    q.bind(1, now);
    if (!q.step()) return std::nullopt;
    job = q.int64(0);
    exam = q.int64(1);
  }
  m.db.prepare(
        "UPDATE render_jobs SET state = 'running', lease_owner = ?, lease_expiry = ?, attempts = attempts + 1, "
        "started_at = ?3, updated_at = ?3 WHERE id = ? AND state = 'pending'")
      .bind(1, owner)
      .bind(2, leaseEnd(now, lease))
      .bind(3, now)
      .bind(4, job)
      .run();
  m.setExamStateById(exam, ExamState::Rendering, now);
  auto result = m.job(job);
  tx.commit();
  return result;
}

bool SqliteIndex::renewLease(RowId job, const std::string& owner, Timestamp now, std::chrono::milliseconds lease) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(
      "UPDATE render_jobs SET lease_expiry = ?, updated_at = ? WHERE id = ? AND state = 'running' AND lease_owner = ?");
  q.bind(1, leaseEnd(now, lease)).bind(2, now).bind(3, job).bind(4, owner).run();
  return q.changes() == 1;
}

bool SqliteIndex::finishRenderJob(RowId job, const std::string& owner, Timestamp now, const std::string& attention) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  Transaction tx(m.db);
  Statement q = m.db.prepare(
      "UPDATE render_jobs SET state = 'finished', lease_owner = '', lease_expiry = 0, last_error = '', attention = ?4, "
      "finished_at = ?1, updated_at = ?1 WHERE id = ?2 AND state = 'running' AND lease_owner = ?3 RETURNING exam_id");
  q.bind(1, now).bind(2, job).bind(3, owner).bind(4, attention);
  if (!q.step()) return false;
  const RowId exam = q.int64(0);
  q.run();
  m.setExamStateById(exam, ExamState::Finished, now, attention);
  m.db.prepare(
        "INSERT INTO exam_versions (exam_id, version, job_id, reason, attention, published_at) "
        "SELECT ?1, coalesce(max(version), 0) + 1, ?2, (SELECT reason FROM render_jobs WHERE id = ?2), ?3, ?4 "
        "FROM exam_versions WHERE exam_id = ?1")
      .bind(1, exam)
      .bind(2, job)
      .bind(3, attention)
      .bind(4, now)
      .run();
  tx.commit();
  return true;
}

std::vector<ExamVersion> SqliteIndex::listExamVersions(const std::string& examCode) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(
      "SELECT v.version, v.job_id, v.reason, v.attention, v.published_at FROM exam_versions v "
      "JOIN exams e ON e.id = v.exam_id WHERE e.code = ? ORDER BY v.version");
  q.bind(1, examCode);
  std::vector<ExamVersion> out;
  while (q.step()) out.push_back({q.int32(0), q.int64(1), q.text(2), q.text(3), q.int64(4)});
  return out;
}

std::optional<JobState> SqliteIndex::failRenderJob(RowId job, const std::string& owner, const std::string& error,
                                                   Timestamp now, const RetryPolicy& policy) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  Transaction tx(m.db);
  int attempts = 0;
  RowId exam = 0;
  {
    Statement q = m.db.prepare(
        "SELECT attempts, exam_id FROM render_jobs WHERE id = ? AND state = 'running' AND lease_owner = ?");
    q.bind(1, job).bind(2, owner);
    if (!q.step()) return std::nullopt;
    attempts = q.int32(0);
    exam = q.int64(1);
  }
  const bool retry = attempts <= policy.retries;
  const JobState next = retry ? JobState::Pending : JobState::Failed;
  m.db.prepare(
        "UPDATE render_jobs SET state = ?, lease_owner = '', lease_expiry = 0, last_error = ?, not_before = ?, "
        "finished_at = ?, updated_at = ? WHERE id = ?")
      .bind(1, jobStateName(next))
      .bind(2, clip(error))
      .bind(3, retry ? backoffUntil(now, policy.backoff, attempts) : 0)
      .bind(4, retry ? 0 : now)
      .bind(5, now)
      .bind(6, job)
      .run();
  m.setExamStateById(exam, retry ? ExamState::Queued : ExamState::Failed, now);
  tx.commit();
  return next;
}

int SqliteIndex::requeueExpiredJobs(Timestamp now) {
  std::lock_guard lock(impl_->mutex);
  return impl_->requeue("lease_expiry < ?1", now, now);
}

int SqliteIndex::requeueJobsOf(const std::string& owner, Timestamp now) {
  std::lock_guard lock(impl_->mutex);
  return impl_->requeue("lease_owner = ?1", owner, now);
}

bool SqliteIndex::retryExam(const std::string& examCode, Timestamp now) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  Transaction tx(m.db);
  const auto exam = m.examId(examCode);
  if (!exam) return false;
  RowId job = 0;
  {
    Statement q = m.db.prepare("SELECT id, state FROM render_jobs WHERE exam_id = ? ORDER BY id DESC LIMIT 1");
    q.bind(1, *exam);
    if (!q.step()) return false;
    const std::string state = q.text(1);
    if (state != "failed" && state != "finished") return false;
    job = q.int64(0);
  }
  m.db.prepare(
        "UPDATE render_jobs SET state = 'pending', attempts = 0, not_before = 0, finished_at = 0, updated_at = ? "
        "WHERE id = ?")
      .bind(1, now)
      .bind(2, job)
      .run();
  m.setExamStateById(*exam, ExamState::Queued, now);
  tx.commit();
  return true;
}

std::optional<RenderJob> SqliteIndex::findRenderJob(RowId job) {
  std::lock_guard lock(impl_->mutex);
  return impl_->job(job);
}

std::vector<RenderJob> SqliteIndex::listRenderJobs(std::optional<JobState> state) {
  std::lock_guard lock(impl_->mutex);
  // Two statements: "?1 IS NULL OR state = ?1" is one plan for both, a scan of every job
  // (10^5 finished ones at scale) for the few pending ones renderd counts every 5 s.
  Statement q = state ? impl_->db.prepare(sql(kJobColumns, "WHERE j.state = ? ORDER BY j.id"))
                      : impl_->db.prepare(sql(kJobColumns, "ORDER BY j.id"));
  if (state) q.bind(1, jobStateName(*state));
  std::vector<RenderJob> out;
  while (q.step()) out.push_back(readJob(q));
  return out;
}

// ---------------------------------------------------------------- clinics

ClinicRecord SqliteIndex::addClinic(const std::string& name, ClinicRole role, const std::string& keyHash,
                                    Timestamp now) {
  if (name.empty() || !vocabulary::isPlainText(name, 128)) throwBadInput("clinic " + name, "a clinic name is 1..128 characters without controls");
  if (!isHexDigest(keyHash)) throwBadInput("clinic " + name, "the key hash must be 64 lower-case hex digits");
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(
      "INSERT INTO clinics (name, role, key_hash, created_at) VALUES (?, ?, ?, ?) "
      "ON CONFLICT (name) DO UPDATE SET role = excluded.role, key_hash = excluded.key_hash, revoked = 0, "
      "revoked_at = 0 RETURNING id, name, role, revoked, created_at, revoked_at");
  q.bind(1, name).bind(2, clinicRoleName(role)).bind(3, keyHash).bind(4, now);
  if (!q.step()) impl_->db.fail("clinic upsert returned no row");
  ClinicRecord r = readClinic(q);
  q.run();
  return r;
}

bool SqliteIndex::revokeClinic(const std::string& name, Timestamp now) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare("UPDATE clinics SET revoked = 1, revoked_at = ? WHERE name = ? AND revoked = 0");
  q.bind(1, now).bind(2, name).run();
  return q.changes() == 1;
}

std::optional<ClinicRecord> SqliteIndex::findClinicByKeyHash(const std::string& keyHash) {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(sql(kClinicColumns, "WHERE key_hash = ? AND revoked = 0"));
  q.bind(1, keyHash);
  if (!q.step()) return std::nullopt;
  return readClinic(q);
}

std::vector<ClinicRecord> SqliteIndex::listClinics() {
  std::lock_guard lock(impl_->mutex);
  Statement q = impl_->db.prepare(sql(kClinicColumns, "ORDER BY name"));
  std::vector<ClinicRecord> out;
  while (q.step()) out.push_back(readClinic(q));
  return out;
}

}  // namespace divitor::archive
