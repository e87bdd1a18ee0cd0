#include "core/archive/pg_index.h"

#include <algorithm>
#include <mutex>

#include "core/archive/index_rows.h"
#include "core/archive/index_rules.h"
#include "core/archive/pg_schema.h"
#include "core/error/error.h"
#include "core/vocabulary/plain_text.h"

namespace divitor::archive {

namespace {

// Serialises exam creation across nodes: a study whose series complete on two nodes at
// once must find one exam, and a receipt registered meanwhile the same one.
constexpr const char* kExamLock = "SELECT pg_advisory_xact_lock(1145656917)";

// ASCII-only case folding, as SQLite's LIKE does (ILIKE would fold by the locale).
constexpr const char* kAsciiLower = "translate(e.patient_name, 'ABCDEFGHIJKLMNOPQRSTUVWXYZ', 'abcdefghijklmnopqrstuvwxyz')";

std::string asciiLower(std::string s) {
  for (char& c : s)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return s;
}

template <typename T, typename Reader>
std::vector<T> readAll(const PgResult& r, Reader read) {
  std::vector<T> out;
  out.reserve(static_cast<std::size_t>(r.rows()));
  for (int i = 0; i < r.rows(); ++i) out.push_back(read(PgRow{r, i}));
  return out;
}

}  // namespace

struct PgIndex::Impl {
  std::mutex mutex;
  PgConnection db;
  explicit Impl(const PgSettings& settings) : db(settings) {}

  // ---- helpers; the caller holds the mutex ----

  std::optional<SeriesRecord> series(const std::string& uid) {
    PgResult r = db.exec(sql(kSeriesColumns, "WHERE s.series_uid = $1"), params(uid));
    if (r.rows() == 0) return std::nullopt;
    return readSeries(PgRow{r, 0});
  }

  std::optional<InstanceRecord> instance(const std::string& sopUid) {
    PgResult r = db.exec(sql(kInstanceColumns, "WHERE i.sop_uid = $1"), params(sopUid));
    if (r.rows() == 0) return std::nullopt;
    return readInstance(PgRow{r, 0});
  }

  std::optional<RowId> examId(const std::string& code) {
    PgResult r = db.exec("SELECT id FROM exams WHERE code = $1", params(code));
    if (r.rows() == 0) return std::nullopt;
    return r.int64(0, 0);
  }

  RowId requireExamId(const std::string& code) {
    auto id = examId(code);
    if (!id) throwBadInput("exam " + code, "no such exam in the index");
    return *id;
  }

  std::map<std::string, std::string> examFields(RowId id) {
    std::map<std::string, std::string> fields;
    PgResult r = db.exec("SELECT name, value FROM exam_fields WHERE exam_id = $1", params(id));
    for (int i = 0; i < r.rows(); ++i) fields.emplace(r.text(i, 0), r.text(i, 1));
    return fields;
  }

  std::optional<ExamRecord> exam(const char* where, const auto& key) {
    PgResult r = db.exec(sql(kExamColumns, where), params(key));
    if (r.rows() == 0) return std::nullopt;
    ExamRecord e = readExam(PgRow{r, 0});
    e.supplementary = examFields(e.id);
    return e;
  }

  std::optional<RenderJob> job(RowId id) {
    PgResult r = db.exec(sql(kJobColumns, "WHERE j.id = $1"), params(id));
    if (r.rows() == 0) return std::nullopt;
    return readJob(PgRow{r, 0});
  }

  // Any new state but a finish clears the attention of the previous render.
  void setExamStateById(RowId id, ExamState state, Timestamp now, const std::string& attention = "") {
    db.exec("UPDATE exams SET state = $1, updated_at = $2, attention = $3 WHERE id = $4",
            params(examStateName(state), now, attention, id));
  }

  void updateSeriesCount(RowId seriesId) {
    db.exec("UPDATE series SET instance_count = (SELECT count(*) FROM instances WHERE series_id = $1) WHERE id = $1",
            params(seriesId));
  }

  // The common arrival (patient and study already known, nothing to fill in) only reads:
  // an upsert would lock and rewrite their rows for every instance.
  std::optional<RowId> knownPatient(const InstanceArrival& a) {
    PgResult r = db.exec(
        "SELECT id FROM patients WHERE patient_id = $1 AND (name != '' OR $2 = '') AND "
        "(birth_date != '' OR $3 = '') AND (sex != '' OR $4 = '')",
        params(a.patientId, a.patientName, a.patientBirthDate, a.patientSex));
    if (r.rows() == 0) return std::nullopt;
    return r.int64(0, 0);
  }

  std::optional<RowId> knownStudy(const InstanceArrival& a) {
    PgResult r = db.exec(
        "SELECT id FROM studies WHERE study_uid = $1 AND (date != '' OR $2 = '') AND (time != '' OR $3 = '') AND "
        "(accession != '' OR $4 = '') AND (description != '' OR $5 = '')",
        params(a.studyUid, a.studyDate, a.studyTime, a.accessionNumber, a.studyDescription));
    if (r.rows() == 0) return std::nullopt;
    return r.int64(0, 0);
  }

  RowId upsertPatient(const InstanceArrival& a) {
    if (auto known = knownPatient(a)) return *known;
    PgResult r = db.exec(
        "INSERT INTO patients AS p (patient_id, name, birth_date, sex) VALUES ($1, $2, $3, $4) "
        "ON CONFLICT (patient_id) DO UPDATE SET "
        "name = CASE WHEN p.name = '' THEN excluded.name ELSE p.name END, "
        "birth_date = CASE WHEN p.birth_date = '' THEN excluded.birth_date ELSE p.birth_date END, "
        "sex = CASE WHEN p.sex = '' THEN excluded.sex ELSE p.sex END RETURNING id",
        params(a.patientId, a.patientName, a.patientBirthDate, a.patientSex));
    if (r.rows() != 1) db.fail("patient upsert returned no row");
    return r.int64(0, 0);
  }

  RowId upsertStudy(const InstanceArrival& a, RowId patient) {
    if (auto known = knownStudy(a)) return *known;
    PgResult r = db.exec(
        "INSERT INTO studies AS s (patient_id, study_uid, date, time, accession, description) "
        "VALUES ($1, $2, $3, $4, $5, $6) ON CONFLICT (study_uid) DO UPDATE SET "
        "date = CASE WHEN s.date = '' THEN excluded.date ELSE s.date END, "
        "time = CASE WHEN s.time = '' THEN excluded.time ELSE s.time END, "
        "accession = CASE WHEN s.accession = '' THEN excluded.accession ELSE s.accession END, "
        "description = CASE WHEN s.description = '' THEN excluded.description ELSE s.description END RETURNING id",
        params(patient, a.studyUid, a.studyDate, a.studyTime, a.accessionNumber, a.studyDescription));
    if (r.rows() != 1) db.fail("study upsert returned no row");
    return r.int64(0, 0);
  }

  // The series row; created (receiving, no instances) when absent. Two nodes creating it
  // at once: the unique series_uid lets one insert, the other waits and finds it.
  std::pair<RowId, bool> ensureSeries(const InstanceArrival& a, RowId study) {
    {
      PgResult r = db.exec("SELECT id FROM series WHERE series_uid = $1", params(a.seriesUid));
      if (r.rows() == 1) return {r.int64(0, 0), false};
    }
    PgResult r = db.exec(
        "INSERT INTO series (study_id, series_uid, modality, description, protocol_name, body_part, number, state, "
        "directory, first_arrival, last_arrival) VALUES ($1, $2, $3, $4, $5, $6, $7, 'receiving', $8, $9, $9) "
        "ON CONFLICT (series_uid) DO NOTHING RETURNING id",
        params(study, a.seriesUid, a.modality, a.seriesDescription, a.protocolName, a.bodyPartExamined,
               a.seriesNumber, a.seriesDirectory, a.receivedAt));
    if (r.rows() == 1) return {r.int64(0, 0), true};
    PgResult again = db.exec("SELECT id FROM series WHERE series_uid = $1", params(a.seriesUid));
    if (again.rows() != 1) db.fail("series " + a.seriesUid + " neither inserted nor found");
    return {again.int64(0, 0), false};
  }

  PgParams instanceParams(const InstanceArrival& a, RowId seriesId) {
    return params(seriesId, a.sopInstanceUid, a.sopClassUid, a.transferSyntaxUid, a.path, a.size, a.fingerprint,
                  a.callingAe, a.receivedAt);
  }

  // Pending again: the lease is dropped and the interrupted attempt does not count.
  int requeue(const char* condition, const auto& key, Timestamp now) {
    PgTransaction tx(db);
    db.exec(std::string("UPDATE exams SET state = 'queued', updated_at = $2 WHERE id IN "
                        "(SELECT exam_id FROM render_jobs WHERE state = 'running' AND ") +
                condition + ")",
            params(key, now));
    PgResult r = db.exec(std::string("UPDATE render_jobs SET state = 'pending', lease_owner = '', lease_expiry = 0, "
                                     "attempts = GREATEST(attempts - 1, 0), updated_at = $2 WHERE state = 'running' AND ") +
                             condition,
                         params(key, now));
    tx.commit();
    return r.affected();
  }
};

PgIndex::PgIndex(const PgSettings& settings, const PgOptions& options) {
  const int target = options.migrateTo == 0 ? kSchemaVersion : options.migrateTo;
  if (target < 1 || target > kSchemaVersion) throwUsage("PgIndex: migrateTo must be 1.." + std::to_string(kSchemaVersion));
  impl_ = std::make_unique<Impl>(settings);
  if (latestPgSchemaVersion() != kSchemaVersion)
    throw Error(ErrorKind::Internal, impl_->db.description(), "PostgreSQL schema steps and kSchemaVersion disagree");
  migratePgSchema(impl_->db, target);
}

PgIndex::~PgIndex() = default;

int PgIndex::schemaVersion() {
  std::lock_guard lock(impl_->mutex);
  return readPgSchemaVersion(impl_->db);
}

// ---------------------------------------------------------------- instances, series

ArrivalResult PgIndex::recordArrival(const InstanceArrival& a, DuplicateAction onDuplicate) {
  if (a.sopInstanceUid.empty() || a.seriesUid.empty() || a.studyUid.empty())
    throwBadInput("instance " + a.sopInstanceUid, "SOP Instance, Series and Study UIDs are required");
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  PgTransaction tx(m.db);
  ArrivalResult result;
  const RowId patient = m.upsertPatient(a);
  const RowId study = m.upsertStudy(a, patient);
  const auto [seriesId, created] = m.ensureSeries(a, study);
  result.seriesCreated = created;
  // The unique sop_uid decides: of two nodes storing one instance at once, one inserts;
  // the other waits for its commit and sees a duplicate.
  PgResult inserted = m.db.exec(
      "INSERT INTO instances (series_id, sop_uid, sop_class, transfer_syntax, path, size, fingerprint, calling_ae, "
      "received_at) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9) ON CONFLICT (sop_uid) DO NOTHING RETURNING id",
      m.instanceParams(a, seriesId));
  if (inserted.rows() == 1) {
    result.outcome = ArrivalResult::Inserted;
  } else {
    const auto existing = m.instance(a.sopInstanceUid);
    if (!existing) m.db.fail("instance " + a.sopInstanceUid + " neither inserted nor found");
    if (onDuplicate == DuplicateAction::Keep) {
      result.outcome = ArrivalResult::Duplicate;
      result.instance = *existing;
      result.series = *m.series(existing->seriesUid);
      return result;  // rolled back: no empty series or study is left for a duplicate
    }
    m.db.exec(
        "UPDATE instances SET series_id = $1, sop_class = $3, transfer_syntax = $4, path = $5, size = $6, "
        "fingerprint = $7, calling_ae = $8, received_at = $9 WHERE sop_uid = $2",
        m.instanceParams(a, seriesId));
    if (existing->seriesId != seriesId) m.updateSeriesCount(existing->seriesId);
    result.outcome = ArrivalResult::Replaced;
  }
  m.db.exec(
      "UPDATE series SET last_arrival = GREATEST(last_arrival, $1), state = 'receiving', error = '', "
      "instance_count = CASE WHEN $3::int = 1 THEN instance_count + 1 "
      "ELSE (SELECT count(*) FROM instances WHERE series_id = $2) END WHERE id = $2",
      params(a.receivedAt, seriesId, result.outcome == ArrivalResult::Inserted ? 1 : 0));
  result.instance = *m.instance(a.sopInstanceUid);
  result.series = *m.series(a.seriesUid);
  tx.commit();
  return result;
}

std::optional<InstanceRecord> PgIndex::findInstance(const std::string& sopInstanceUid) {
  std::lock_guard lock(impl_->mutex);
  return impl_->instance(sopInstanceUid);
}

std::vector<InstanceRecord> PgIndex::listSeriesInstances(const std::string& seriesUid) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(sql(kInstanceColumns, "WHERE s.series_uid = $1 ORDER BY i.id"), params(seriesUid));
  return readAll<InstanceRecord>(r, [](const PgRow& row) { return readInstance(row); });
}

std::vector<InstanceRecord> PgIndex::listInstances(RowId afterId, int limit) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(sql(kInstanceColumns, "WHERE i.id > $1 ORDER BY i.id LIMIT $2"),
                              params(afterId, std::max(limit, 0)));
  return readAll<InstanceRecord>(r, [](const PgRow& row) { return readInstance(row); });
}

bool PgIndex::removeInstance(const std::string& sopInstanceUid) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  PgTransaction tx(m.db);
  PgResult r = m.db.exec("DELETE FROM instances WHERE sop_uid = $1 RETURNING series_id", params(sopInstanceUid));
  if (r.rows() == 0) return false;
  m.updateSeriesCount(r.int64(0, 0));
  tx.commit();
  return true;
}

std::optional<SeriesRecord> PgIndex::findSeries(const std::string& seriesUid) {
  std::lock_guard lock(impl_->mutex);
  return impl_->series(seriesUid);
}

std::optional<StudyRecord> PgIndex::findStudy(const std::string& studyUid) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(
      "SELECT id, patient_id, study_uid, date, time, accession, description FROM studies WHERE study_uid = $1",
      params(studyUid));
  if (r.rows() == 0) return std::nullopt;
  return StudyRecord{r.int64(0, 0), r.int64(0, 1), r.text(0, 2), r.text(0, 3), r.text(0, 4), r.text(0, 5), r.text(0, 6)};
}

std::optional<PatientRecord> PgIndex::findPatient(const std::string& patientId) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec("SELECT id, patient_id, name, birth_date, sex FROM patients WHERE patient_id = $1",
                              params(patientId));
  if (r.rows() == 0) return std::nullopt;
  return PatientRecord{r.int64(0, 0), r.text(0, 1), r.text(0, 2), r.text(0, 3), r.text(0, 4)};
}

bool PgIndex::touchSeries(const std::string& seriesUid, Timestamp at) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec("UPDATE series SET last_arrival = GREATEST(last_arrival, $1) WHERE series_uid = $2",
                              params(at, seriesUid));
  return r.affected() == 1;
}

std::vector<SeriesRecord> PgIndex::listStableSeries(Timestamp cutoff) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(
      sql(kSeriesColumns, "WHERE s.state = 'receiving' AND s.last_arrival <= $1 ORDER BY s.last_arrival, s.id"),
      params(cutoff));
  return readAll<SeriesRecord>(r, [](const PgRow& row) { return readSeries(row); });
}

bool PgIndex::claimSeries(const std::string& seriesUid, const std::string& owner, Timestamp now,
                          std::chrono::milliseconds lease) {
  if (owner.empty()) throwBadInput("series " + seriesUid, "a claim needs an owner name");
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(
      "UPDATE series SET claim_owner = $1, claim_until = $2 "
      "WHERE series_uid = $3 AND state = 'receiving' AND claim_until < $4",
      params(owner, now + lease.count(), seriesUid, now));
  return r.affected() == 1;
}

void PgIndex::markSeriesComplete(const std::string& seriesUid, const std::string& headerPath) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(
      "UPDATE series SET state = 'complete', header_path = $1, error = '', claim_owner = '', claim_until = 0 "
      "WHERE series_uid = $2",
      params(headerPath, seriesUid));
  if (r.affected() != 1) throwBadInput("series " + seriesUid, "no such series in the index");
}

bool PgIndex::completeSeriesIfUnchanged(const std::string& seriesUid, const std::string& headerPath,
                                        std::int64_t instancesSeen, Timestamp lastArrivalSeen) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(
      "UPDATE series SET state = 'complete', header_path = $1, error = '', claim_owner = '', claim_until = 0 "
      "WHERE series_uid = $2 AND instance_count = $3 AND last_arrival <= $4",
      params(headerPath, seriesUid, instancesSeen, lastArrivalSeen));
  if (r.affected() == 1) return true;
  PgResult release =
      impl_->db.exec("UPDATE series SET claim_owner = '', claim_until = 0 WHERE series_uid = $1", params(seriesUid));
  if (release.affected() != 1) throwBadInput("series " + seriesUid, "no such series in the index");
  return false;
}

void PgIndex::markSeriesFailed(const std::string& seriesUid, const std::string& reason) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(
      "UPDATE series SET state = 'failed', error = $1, claim_owner = '', claim_until = 0 WHERE series_uid = $2",
      params(clip(reason), seriesUid));
  if (r.affected() != 1) throwBadInput("series " + seriesUid, "no such series in the index");
}

void PgIndex::setSeriesArch(const std::string& seriesUid, std::optional<batch::Arch> arch) {
  std::lock_guard lock(impl_->mutex);
  std::optional<std::string> name;
  if (arch) name = batch::archName(*arch);
  PgResult r = impl_->db.exec("UPDATE series SET arch = $1 WHERE series_uid = $2", params(name, seriesUid));
  if (r.affected() != 1) throwBadInput("series " + seriesUid, "no such series in the index");
}

void PgIndex::attachSeriesToExam(const std::string& seriesUid, const std::string& examCode) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  PgTransaction tx(m.db);
  const RowId exam = m.requireExamId(examCode);
  PgResult r = m.db.exec("UPDATE series SET exam_id = $1 WHERE series_uid = $2", params(exam, seriesUid));
  if (r.affected() != 1) throwBadInput("series " + seriesUid, "no such series in the index");
  tx.commit();
}

std::vector<SeriesRecord> PgIndex::listExamSeries(const std::string& examCode) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(
      sql(kSeriesColumns, "WHERE s.exam_id = (SELECT id FROM exams WHERE code = $1) ORDER BY s.first_arrival, s.id"),
      params(examCode));
  return readAll<SeriesRecord>(r, [](const PgRow& row) { return readSeries(row); });
}

// ---------------------------------------------------------------- exams

ExamRecord PgIndex::upsertExamForStudy(const ExamMatch& match, Timestamp now) {
  requireExamCode(match.code);
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  PgTransaction tx(m.db);
  m.db.execute(kExamLock);
  std::optional<RowId> found;
  auto first = [&](const std::string& query, const PgParams& p) {
    PgResult r = m.db.exec(query, p);
    if (r.rows() > 0) found = r.int64(0, 0);
  };
  if (!match.accessionNumber.empty()) {
    first("SELECT id FROM exams WHERE accession = $1 ORDER BY id LIMIT 1", params(match.accessionNumber));
    if (!found) first("SELECT id FROM exams WHERE code = $1 AND accession = ''", params(match.code));
  } else {
    first("SELECT id FROM exams WHERE accession = '' AND patient_id = $1 AND study_date = $2 AND study_uid <> '' "
          "ORDER BY id DESC LIMIT 1",
          params(match.patientId, match.studyDate));
  }
  if (found) {
    m.db.exec(
        "UPDATE exams SET "
        "accession = CASE WHEN accession = '' THEN $2 ELSE accession END, "
        "patient_id = CASE WHEN patient_id = '' THEN $3 ELSE patient_id END, "
        "patient_name = CASE WHEN patient_name = '' THEN $4 ELSE patient_name END, "
        "study_date = CASE WHEN study_date = '' THEN $5 ELSE study_date END, "
        "study_uid = CASE WHEN study_uid = '' THEN $6 ELSE study_uid END, "
        "state = CASE WHEN state = 'registered' THEN 'receiving' ELSE state END, "
        "updated_at = $7 WHERE id = $1",
        params(*found, match.accessionNumber, match.patientId, match.patientName, match.studyDate, match.studyUid, now));
  } else {
    if (m.examId(match.code)) throwBadInput("exam " + match.code, "the exam code is already used by another study");
    PgResult r = m.db.exec(
        "INSERT INTO exams (code, accession, patient_id, patient_name, study_date, study_uid, state, created_at, "
        "updated_at) VALUES ($1, $2, $3, $4, $5, $6, 'receiving', $7, $7) RETURNING id",
        params(match.code, match.accessionNumber, match.patientId, match.patientName, match.studyDate, match.studyUid,
               now));
    found = r.int64(0, 0);
  }
  ExamRecord result = *m.exam("WHERE e.id = $1", *found);
  tx.commit();
  return result;
}

std::optional<ExamRecord> PgIndex::findExam(const std::string& code) {
  std::lock_guard lock(impl_->mutex);
  PgTransaction tx(impl_->db);  // one snapshot for the exam and its fields
  impl_->db.execute("SET TRANSACTION ISOLATION LEVEL REPEATABLE READ");
  auto result = impl_->exam("WHERE e.code = $1", code);
  tx.commit();
  return result;
}

void PgIndex::setExamState(const std::string& code, ExamState state, Timestamp now) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec("UPDATE exams SET state = $1, updated_at = $2 WHERE code = $3",
                              params(examStateName(state), now, code));
  if (r.affected() != 1) throwBadInput("exam " + code, "no such exam in the index");
}

ExamRecord PgIndex::registerReceipt(const std::string& code, const Receipt& rc, Timestamp now) {
  requireExamCode(code);
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  PgTransaction tx(m.db);
  m.db.execute(kExamLock);
  m.db.exec(
      "INSERT INTO exams (code, state, created_at, updated_at) VALUES ($1, 'registered', $2, $2) "
      "ON CONFLICT (code) DO NOTHING",
      params(code, now));
  std::optional<std::string> clinic;
  if (!rc.clinic.empty()) clinic = rc.clinic;
  m.db.exec(
      "UPDATE exams SET clinic = $2, receipt_at = $3, receipt_patient_id = $4, receipt_patient_name = $5, "
      "receipt_received_date = $6, receipt_due_date = $7, receipt_notes = $8, "
      "patient_id = CASE WHEN patient_id = '' THEN $4 ELSE patient_id END, "
      "patient_name = CASE WHEN patient_name = '' THEN $5 ELSE patient_name END, updated_at = $3 WHERE code = $1",
      params(code, clinic, now, rc.patientId, rc.patientName, rc.receivedDate, rc.dueDate, rc.notes));
  ExamRecord result = *m.exam("WHERE e.code = $1", code);
  tx.commit();
  return result;
}

void PgIndex::setExamFields(const std::string& code, const std::map<std::string, std::string>& fields,
                            Timestamp now) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  PgTransaction tx(m.db);
  const RowId exam = m.requireExamId(code);
  for (const auto& [name, value] : fields) {
    if (name.empty() || !vocabulary::isPlainText(name, 128)) throwBadInput("exam " + code, "field name must be 1..128 characters without controls");
    if (value.empty()) {
      m.db.exec("DELETE FROM exam_fields WHERE exam_id = $1 AND name = $2", params(exam, name));
    } else {
      m.db.exec(
          "INSERT INTO exam_fields (exam_id, name, value) VALUES ($1, $2, $3) "
          "ON CONFLICT (exam_id, name) DO UPDATE SET value = excluded.value",
          params(exam, name, value));
    }
  }
  m.db.exec("UPDATE exams SET updated_at = $1 WHERE id = $2", params(now, exam));
  tx.commit();
}

ExamPage PgIndex::queryExams(const ExamQuery& query) {
  if (query.offset < 0) throwBadInput("exam query", "offset must be >= 0");
  if (query.limit < 1 || query.limit > 100000) throwBadInput("exam query", "limit must be 1..100000");
  // The WHERE clause is assembled from fixed fragments (one per filter present); values
  // only travel as parameters, and each shape is prepared once and cached.
  std::string where = "WHERE 1 = 1";
  PgParams values;
  int n = 0;
  auto filter = [&](const std::optional<std::string>& value, const std::string& before, const std::string& after = "") {
    if (!value) return;
    where += " AND " + before + "$" + std::to_string(++n) + after;
    values.add(*value);
  };
  filter(query.code, "e.code = ");
  filter(query.patientId, "e.patient_id = ");
  if (query.patientName)
    filter(likeSubstringPattern(asciiLower(*query.patientName)), std::string(kAsciiLower) + " LIKE ", " ESCAPE '\\'");
  filter(query.dateFrom, "e.study_date >= ");
  filter(query.dateTo, "e.study_date <> '' AND e.study_date <= ");
  if (query.state) filter(std::string(examStateName(*query.state)), "e.state = ");
  filter(query.clinic, "e.clinic = ");

  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  PgTransaction tx(m.db);
  m.db.execute("SET TRANSACTION ISOLATION LEVEL REPEATABLE READ");  // the count and the page from one snapshot
  ExamPage page;
  page.total = m.db.exec("SELECT count(*) FROM exams e " + where, values).int64(0, 0);
  PgParams paged = values;
  paged.add(query.limit).add(query.offset);
  PgResult r = m.db.exec(std::string(kExamColumns) + where + " ORDER BY e.study_date DESC, e.code ASC LIMIT $" +
                             std::to_string(n + 1) + " OFFSET $" + std::to_string(n + 2),
                         paged);
  page.exams = readAll<ExamRecord>(r, [](const PgRow& row) { return readExam(row); });
  for (ExamRecord& e : page.exams) e.supplementary = m.examFields(e.id);
  tx.commit();
  return page;
}

// ---------------------------------------------------------------- render jobs

RowId PgIndex::addRenderJob(const std::string& examCode, const std::string& batchPath, Timestamp now,
                            const std::string& reason, const std::string& renderKey) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  PgTransaction tx(m.db);
  // The exam's row lock: two nodes adding a job for one exam at once make one pending job.
  PgResult e = m.db.exec("SELECT id FROM exams WHERE code = $1 FOR UPDATE", params(examCode));
  if (e.rows() == 0) throwBadInput("exam " + examCode, "no such exam in the index");
  const RowId exam = e.int64(0, 0);
  if (!renderKey.empty()) {
    PgResult same = m.db.exec(
        "SELECT id FROM render_jobs WHERE exam_id = $1 AND render_key = $2 AND state IN ('pending','running','finished') "
        "ORDER BY id DESC LIMIT 1",
        params(exam, renderKey));
    if (same.rows() == 1) {
      tx.commit();
      return same.int64(0, 0);
    }
  }
  RowId job = 0;
  PgResult pending =
      m.db.exec("SELECT id FROM render_jobs WHERE exam_id = $1 AND state = 'pending' ORDER BY id LIMIT 1", params(exam));
  if (pending.rows() == 1) {
    job = pending.int64(0, 0);
    m.db.exec("UPDATE render_jobs SET batch_path = $1, updated_at = $2, reason = $3, render_key = $4 WHERE id = $5",
              params(batchPath, now, reason, renderKey, job));
  } else {
    job = m.db
              .exec("INSERT INTO render_jobs (exam_id, batch_path, state, created_at, updated_at, reason, render_key) "
                    "VALUES ($1, $2, 'pending', $3, $3, $4, $5) RETURNING id",
                    params(exam, batchPath, now, reason, renderKey))
              .int64(0, 0);
  }
  m.setExamStateById(exam, ExamState::Queued, now);
  tx.commit();
  return job;
}

std::optional<RenderJob> PgIndex::claimRenderJob(const std::string& owner, Timestamp now,
                                                 std::chrono::milliseconds lease) {
  if (owner.empty()) throwBadInput("render job", "a claim needs an owner name");
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  PgTransaction tx(m.db);
  // SKIP LOCKED: hosts claiming at once each take a different job instead of queueing on
  // one row. The exam's row is locked with its job, so that no other host starts a second
  // job of the same exam before this claim commits.
  PgResult r = m.db.exec(
      "SELECT j.id, j.exam_id FROM render_jobs j JOIN exams e ON e.id = j.exam_id "
      "WHERE j.state = 'pending' AND j.not_before <= $1 "
      "AND NOT EXISTS (SELECT 1 FROM render_jobs o WHERE o.exam_id = j.exam_id AND o.state = 'running') "
      "ORDER BY j.id LIMIT 1 FOR UPDATE OF j, e SKIP LOCKED",
      params(now));
  if (r.rows() == 0) return std::nullopt;
  const RowId job = r.int64(0, 0);
  const RowId exam = r.int64(0, 1);
  m.db.exec(
      "UPDATE render_jobs SET state = 'running', lease_owner = $1, lease_expiry = $2, attempts = attempts + 1, "
      "started_at = $3, updated_at = $3 WHERE id = $4 AND state = 'pending'",
      params(owner, leaseEnd(now, lease), now, job));
  m.setExamStateById(exam, ExamState::Rendering, now);
  auto result = m.job(job);
  tx.commit();
  return result;
}

bool PgIndex::renewLease(RowId job, const std::string& owner, Timestamp now, std::chrono::milliseconds lease) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(
      "UPDATE render_jobs SET lease_expiry = $1, updated_at = $2 WHERE id = $3 AND state = 'running' AND lease_owner = $4",
      params(leaseEnd(now, lease), now, job, owner));
  return r.affected() == 1;
}

bool PgIndex::finishRenderJob(RowId job, const std::string& owner, Timestamp now, const std::string& attention) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  PgTransaction tx(m.db);
  PgResult r = m.db.exec(
      "UPDATE render_jobs SET state = 'finished', lease_owner = '', lease_expiry = 0, last_error = '', attention = $4, "
      "finished_at = $1, updated_at = $1 WHERE id = $2 AND state = 'running' AND lease_owner = $3 RETURNING exam_id",
      params(now, job, owner, attention));
  if (r.rows() == 0) return false;
  const RowId exam = r.int64(0, 0);
  m.setExamStateById(exam, ExamState::Finished, now, attention);
  m.db.exec(
      "INSERT INTO exam_versions (exam_id, version, job_id, reason, attention, published_at) "
      "SELECT $1, coalesce(max(version), 0) + 1, $2, (SELECT reason FROM render_jobs WHERE id = $2), $3, $4 "
      "FROM exam_versions WHERE exam_id = $1",
      params(exam, job, attention, now));
  tx.commit();
  return true;
}

std::vector<ExamVersion> PgIndex::listExamVersions(const std::string& examCode) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(
      "SELECT v.version, v.job_id, v.reason, v.attention, v.published_at FROM exam_versions v "
      "JOIN exams e ON e.id = v.exam_id WHERE e.code = $1 ORDER BY v.version",
      params(examCode));
  std::vector<ExamVersion> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back({r.int32(i, 0), r.int64(i, 1), r.text(i, 2), r.text(i, 3), r.int64(i, 4)});
  return out;
}

std::optional<JobState> PgIndex::failRenderJob(RowId job, const std::string& owner, const std::string& error,
                                               Timestamp now, const RetryPolicy& policy) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  PgTransaction tx(m.db);
  PgResult r = m.db.exec(
      "SELECT attempts, exam_id FROM render_jobs WHERE id = $1 AND state = 'running' AND lease_owner = $2 FOR UPDATE",
      params(job, owner));
  if (r.rows() == 0) return std::nullopt;
  const int attempts = r.int32(0, 0);
  const RowId exam = r.int64(0, 1);
  const bool retry = attempts <= policy.retries;
  const JobState next = retry ? JobState::Pending : JobState::Failed;
  m.db.exec(
      "UPDATE render_jobs SET state = $1, lease_owner = '', lease_expiry = 0, last_error = $2, not_before = $3, "
      "finished_at = $4, updated_at = $5 WHERE id = $6",
      params(jobStateName(next), clip(error), retry ? backoffUntil(now, policy.backoff, attempts) : Timestamp{0},
             retry ? Timestamp{0} : now, now, job));
  m.setExamStateById(exam, retry ? ExamState::Queued : ExamState::Failed, now);
  tx.commit();
  return next;
}

int PgIndex::requeueExpiredJobs(Timestamp now) {
  std::lock_guard lock(impl_->mutex);
  return impl_->requeue("lease_expiry < $1", now, now);
}

int PgIndex::requeueJobsOf(const std::string& owner, Timestamp now) {
  std::lock_guard lock(impl_->mutex);
  return impl_->requeue("lease_owner = $1", owner, now);
}

bool PgIndex::retryExam(const std::string& examCode, Timestamp now) {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  PgTransaction tx(m.db);
  PgResult e = m.db.exec("SELECT id FROM exams WHERE code = $1 FOR UPDATE", params(examCode));
  if (e.rows() == 0) return false;
  const RowId exam = e.int64(0, 0);
  PgResult r = m.db.exec("SELECT id, state FROM render_jobs WHERE exam_id = $1 ORDER BY id DESC LIMIT 1", params(exam));
  if (r.rows() == 0) return false;
  const std::string state = r.text(0, 1);
  if (state != "failed" && state != "finished") return false;
  m.db.exec(
      "UPDATE render_jobs SET state = 'pending', attempts = 0, not_before = 0, finished_at = 0, updated_at = $1 "
      "WHERE id = $2",
      params(now, r.int64(0, 0)));
  m.setExamStateById(exam, ExamState::Queued, now);
  tx.commit();
  return true;
}

std::optional<RenderJob> PgIndex::findRenderJob(RowId job) {
  std::lock_guard lock(impl_->mutex);
  return impl_->job(job);
}

std::vector<RenderJob> PgIndex::listRenderJobs(std::optional<JobState> state) {
  std::lock_guard lock(impl_->mutex);
  std::optional<std::string> name;
  if (state) name = jobStateName(*state);
  // Two statements: a prepared "$1 IS NULL OR state = $1" may be given a generic plan,
  // which cannot use render_jobs_by_state and scans every job (10^5 finished ones at
  // scale) for the few pending ones renderd counts.
  PgResult r = name ? impl_->db.exec(sql(kJobColumns, "WHERE j.state = $1 ORDER BY j.id"), params(*name))
                    : impl_->db.exec(sql(kJobColumns, "ORDER BY j.id"));
  return readAll<RenderJob>(r, [](const PgRow& row) { return readJob(row); });
}

// ---------------------------------------------------------------- clinics

ClinicRecord PgIndex::addClinic(const std::string& name, ClinicRole role, const std::string& keyHash, Timestamp now) {
  if (name.empty() || !vocabulary::isPlainText(name, 128)) throwBadInput("clinic " + name, "a clinic name is 1..128 characters without controls");
  if (!isHexDigest(keyHash)) throwBadInput("clinic " + name, "the key hash must be 64 lower-case hex digits");
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(
      "INSERT INTO clinics (name, role, key_hash, created_at) VALUES ($1, $2, $3, $4) "
      "ON CONFLICT (name) DO UPDATE SET role = excluded.role, key_hash = excluded.key_hash, revoked = 0, "
      "revoked_at = 0 RETURNING id, name, role, revoked, created_at, revoked_at",
      params(name, clinicRoleName(role), keyHash, now));
  if (r.rows() != 1) impl_->db.fail("clinic upsert returned no row");
  return readClinic(PgRow{r, 0});
}

bool PgIndex::revokeClinic(const std::string& name, Timestamp now) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec("UPDATE clinics SET revoked = 1, revoked_at = $1 WHERE name = $2 AND revoked = 0",
                              params(now, name));
  return r.affected() == 1;
}

std::optional<ClinicRecord> PgIndex::findClinicByKeyHash(const std::string& keyHash) {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(sql(kClinicColumns, "WHERE key_hash = $1 AND revoked = 0"), params(keyHash));
  if (r.rows() == 0) return std::nullopt;
  return readClinic(PgRow{r, 0});
}

std::vector<ClinicRecord> PgIndex::listClinics() {
  std::lock_guard lock(impl_->mutex);
  PgResult r = impl_->db.exec(sql(kClinicColumns, "ORDER BY name"));
  return readAll<ClinicRecord>(r, [](const PgRow& row) { return readClinic(row); });
}

}  // namespace divitor::archive
