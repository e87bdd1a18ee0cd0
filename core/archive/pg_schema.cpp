#include "core/archive/pg_schema.h"

#include <string>
#include <vector>

#include "core/error/error.h"

namespace divitor::archive {

namespace {

// Any constant: the key of the advisory lock that serialises migrations.
constexpr const char* kMigrationLock = "SELECT pg_advisory_xact_lock(1145656916)";

// v1: the tables of the first release (times are ms since the epoch, as in SQLite; text
// compared and ordered byte by byte, as SQLite's BINARY collation does).
// PostgreSQL only: a pending job notifies channel divitor_jobs at commit, so that render
// hosts listening wake at once (a retry, a requeue or a re-render included).
constexpr const char* kVersion1 = R"sql(
CREATE TABLE schema_version (version INTEGER NOT NULL);
INSERT INTO schema_version (version) VALUES (0);
CREATE TABLE patients (
  id BIGSERIAL PRIMARY KEY,
  patient_id TEXT COLLATE "C" NOT NULL UNIQUE,
  name TEXT COLLATE "C" NOT NULL DEFAULT '',
  birth_date TEXT COLLATE "C" NOT NULL DEFAULT '',
  sex TEXT COLLATE "C" NOT NULL DEFAULT '');
CREATE TABLE studies (
  id BIGSERIAL PRIMARY KEY,
  patient_id BIGINT NOT NULL REFERENCES patients(id),
  study_uid TEXT COLLATE "C" NOT NULL UNIQUE,
  date TEXT COLLATE "C" NOT NULL DEFAULT '',
  time TEXT COLLATE "C" NOT NULL DEFAULT '',
  accession TEXT COLLATE "C" NOT NULL DEFAULT '',
  description TEXT COLLATE "C" NOT NULL DEFAULT '');
CREATE TABLE exams (
  id BIGSERIAL PRIMARY KEY,
  code TEXT COLLATE "C" NOT NULL UNIQUE,
  accession TEXT COLLATE "C" NOT NULL DEFAULT '',
  patient_id TEXT COLLATE "C" NOT NULL DEFAULT '',
  patient_name TEXT COLLATE "C" NOT NULL DEFAULT '',
  study_date TEXT COLLATE "C" NOT NULL DEFAULT '',
  study_uid TEXT COLLATE "C" NOT NULL DEFAULT '',
  state TEXT COLLATE "C" NOT NULL CHECK (state IN ('registered','receiving','queued','rendering','finished','failed')),
  clinic TEXT COLLATE "C",
  receipt_at BIGINT NOT NULL DEFAULT 0,
  receipt_patient_id TEXT COLLATE "C" NOT NULL DEFAULT '',
  receipt_patient_name TEXT COLLATE "C" NOT NULL DEFAULT '',
  receipt_received_date TEXT COLLATE "C" NOT NULL DEFAULT '',
  receipt_due_date TEXT COLLATE "C" NOT NULL DEFAULT '',
  receipt_notes TEXT COLLATE "C" NOT NULL DEFAULT '',
  created_at BIGINT NOT NULL,
  updated_at BIGINT NOT NULL);
CREATE TABLE series (
  id BIGSERIAL PRIMARY KEY,
  study_id BIGINT NOT NULL REFERENCES studies(id),
  exam_id BIGINT REFERENCES exams(id),
  series_uid TEXT COLLATE "C" NOT NULL UNIQUE,
  modality TEXT COLLATE "C" NOT NULL DEFAULT '',
  description TEXT COLLATE "C" NOT NULL DEFAULT '',
  protocol_name TEXT COLLATE "C" NOT NULL DEFAULT '',
  body_part TEXT COLLATE "C" NOT NULL DEFAULT '',
  number INTEGER,
  state TEXT COLLATE "C" NOT NULL CHECK (state IN ('receiving','complete','failed')),
  arch TEXT COLLATE "C" CHECK (arch IN ('maxillary','mandible','both')),
  directory TEXT COLLATE "C" NOT NULL DEFAULT '',
  header_path TEXT COLLATE "C" NOT NULL DEFAULT '',
  error TEXT COLLATE "C" NOT NULL DEFAULT '',
  instance_count BIGINT NOT NULL DEFAULT 0,
  first_arrival BIGINT NOT NULL,
  last_arrival BIGINT NOT NULL);
CREATE INDEX series_by_state ON series (state, last_arrival);
CREATE INDEX series_by_exam ON series (exam_id);
CREATE TABLE instances (
  id BIGSERIAL PRIMARY KEY,
  series_id BIGINT NOT NULL REFERENCES series(id),
  sop_uid TEXT COLLATE "C" NOT NULL UNIQUE,
  sop_class TEXT COLLATE "C" NOT NULL DEFAULT '',
  transfer_syntax TEXT COLLATE "C" NOT NULL DEFAULT '',
  path TEXT COLLATE "C" NOT NULL,
  size BIGINT NOT NULL,
  sha256 TEXT COLLATE "C" NOT NULL DEFAULT '',
  calling_ae TEXT COLLATE "C" NOT NULL DEFAULT '',
  received_at BIGINT NOT NULL);
CREATE INDEX instances_by_series ON instances (series_id);
CREATE TABLE render_jobs (
  id BIGSERIAL PRIMARY KEY,
  exam_id BIGINT NOT NULL REFERENCES exams(id),
  batch_path TEXT COLLATE "C" NOT NULL,
  state TEXT COLLATE "C" NOT NULL CHECK (state IN ('pending','running','finished','failed')),
  attempts INTEGER NOT NULL DEFAULT 0,
  lease_owner TEXT COLLATE "C" NOT NULL DEFAULT '',
  lease_expiry BIGINT NOT NULL DEFAULT 0,
  last_error TEXT COLLATE "C" NOT NULL DEFAULT '',
  created_at BIGINT NOT NULL,
  updated_at BIGINT NOT NULL,
  started_at BIGINT NOT NULL DEFAULT 0,
  finished_at BIGINT NOT NULL DEFAULT 0);
CREATE INDEX render_jobs_by_state ON render_jobs (state, id);
CREATE TABLE clinics (
  id BIGSERIAL PRIMARY KEY,
  name TEXT COLLATE "C" NOT NULL UNIQUE,
  role TEXT COLLATE "C" NOT NULL CHECK (role IN ('clinic','lab')),
  key_hash TEXT COLLATE "C" NOT NULL,
  revoked INTEGER NOT NULL DEFAULT 0,
  created_at BIGINT NOT NULL,
  revoked_at BIGINT NOT NULL DEFAULT 0);
CREATE FUNCTION divitor_notify_job() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
  PERFORM pg_notify('divitor_jobs', '');
  RETURN NULL;
END $$;
CREATE TRIGGER render_jobs_notify AFTER INSERT OR UPDATE OF state ON render_jobs
  FOR EACH ROW WHEN (NEW.state = 'pending') EXECUTE FUNCTION divitor_notify_job();
)sql";

// v2: retry backoff, the lab's supplementary exam fields, the query endpoint's indexes.
constexpr const char* kVersion2 = R"sql(
ALTER TABLE render_jobs ADD COLUMN not_before BIGINT NOT NULL DEFAULT 0;
CREATE TABLE exam_fields (
  exam_id BIGINT NOT NULL REFERENCES exams(id) ON DELETE CASCADE,
  name TEXT COLLATE "C" NOT NULL,
  value TEXT COLLATE "C" NOT NULL,
  PRIMARY KEY (exam_id, name));
CREATE INDEX exams_by_date ON exams (study_date DESC, code);
CREATE INDEX exams_by_clinic ON exams (clinic, study_date DESC, code);
CREATE INDEX exams_by_patient ON exams (patient_id, study_date);
CREATE INDEX exams_by_accession ON exams (accession);
CREATE INDEX exams_by_state ON exams (state, study_date DESC, code);
CREATE UNIQUE INDEX clinics_by_key ON clinics (key_hash);
CREATE INDEX render_jobs_by_exam ON render_jobs (exam_id, state);
)sql";

// v3: fingerprints are XXH3-128; the old SHA-256 values stay, marked as such.
constexpr const char* kVersion3 = R"sql(
ALTER TABLE instances RENAME COLUMN sha256 TO fingerprint;
UPDATE instances SET fingerprint = 'sha256:' || fingerprint WHERE fingerprint != '';
)sql";

// v4: attention of partial exams and jobs, a job's reason, every published exam version.
constexpr const char* kVersion4 = R"sql(
ALTER TABLE exams ADD COLUMN attention TEXT COLLATE "C" NOT NULL DEFAULT '';
ALTER TABLE render_jobs ADD COLUMN attention TEXT COLLATE "C" NOT NULL DEFAULT '';
ALTER TABLE render_jobs ADD COLUMN reason TEXT COLLATE "C" NOT NULL DEFAULT '';
CREATE TABLE exam_versions (
  id BIGSERIAL PRIMARY KEY,
  exam_id BIGINT NOT NULL REFERENCES exams(id),
  version INTEGER NOT NULL,
  job_id BIGINT NOT NULL REFERENCES render_jobs(id),
  reason TEXT COLLATE "C" NOT NULL DEFAULT '',
  attention TEXT COLLATE "C" NOT NULL DEFAULT '',
  published_at BIGINT NOT NULL,
  UNIQUE (exam_id, version));
)sql";

// v5: series claims of SCP nodes and the render key of a job (as sqlite_schema.cpp says).
constexpr const char* kVersion5 = R"sql(
ALTER TABLE series ADD COLUMN claim_owner TEXT COLLATE "C" NOT NULL DEFAULT '';
ALTER TABLE series ADD COLUMN claim_until BIGINT NOT NULL DEFAULT 0;
ALTER TABLE render_jobs ADD COLUMN render_key TEXT COLLATE "C" NOT NULL DEFAULT '';
)sql";

// v6: a clinic's exams by state and by patient, in the endpoint's order (as sqlite_schema.cpp says).
constexpr const char* kVersion6 = R"sql(
CREATE INDEX exams_by_clinic_state ON exams (clinic, state, study_date DESC, code);
CREATE INDEX exams_by_clinic_patient ON exams (clinic, patient_id, study_date DESC, code);
)sql";

const std::vector<const char*>& steps() {
  static const std::vector<const char*> all = {kVersion1, kVersion2, kVersion3, kVersion4, kVersion5, kVersion6};
  return all;
}

}  // namespace

int latestPgSchemaVersion() { return static_cast<int>(steps().size()); }

int readPgSchemaVersion(PgConnection& db) {
  PgResult has = db.exec("SELECT to_regclass('schema_version') IS NOT NULL");
  if (has.text(0, 0) != "t") {
    PgResult tables = db.exec("SELECT count(*) FROM pg_tables WHERE schemaname = current_schema()");
    if (tables.int64(0, 0) != 0)
      throwBadInput(db.description(), "a database without schema_version: not a DIVITOR index");
    return 0;
  }
  PgResult version = db.exec("SELECT version FROM schema_version");
  if (version.rows() != 1) throwBadInput(db.description(), "schema_version must hold one row");
  return version.int32(0, 0);
}

void migratePgSchema(PgConnection& db, int target) {
  while (true) {
    PgTransaction tx(db);
    db.execute(kMigrationLock);
    const int current = readPgSchemaVersion(db);
    if (current > latestPgSchemaVersion())
      throwBadInput(db.description(), "index schema version " + std::to_string(current) +
                                          " is newer than this build knows (" +
                                          std::to_string(latestPgSchemaVersion()) + ")");
    if (current >= target) {
      tx.commit();
      return;
    }
    db.execute(steps()[static_cast<std::size_t>(current)]);
    db.exec("UPDATE schema_version SET version = $1", params(current + 1));
    tx.commit();
  }
}

}  // namespace divitor::archive
