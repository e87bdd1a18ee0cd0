#include "core/archive/sqlite_schema.h"

#include <string>
#include <vector>

#include "core/archive/sqlite_backup.h"
#include "core/archive/sqlite_connection.h"
#include "core/error/error.h"

namespace divitor::archive {

namespace {

// "DIVT": marks the file as a DIVITOR index for tools like `file`.
constexpr const char* kApplicationId = "PRAGMA application_id = 1145656916";

// v1: the tables of the first release.
constexpr const char* kVersion1 = R"sql(
CREATE TABLE schema_version (version INTEGER NOT NULL);
INSERT INTO schema_version (version) VALUES (0);
CREATE TABLE patients (
  id INTEGER PRIMARY KEY,
  patient_id TEXT NOT NULL UNIQUE,
  name TEXT NOT NULL DEFAULT '',
  birth_date TEXT NOT NULL DEFAULT '',
  sex TEXT NOT NULL DEFAULT '');
CREATE TABLE studies (
  id INTEGER PRIMARY KEY,
  patient_id INTEGER NOT NULL REFERENCES patients(id),
  study_uid TEXT NOT NULL UNIQUE,
  date TEXT NOT NULL DEFAULT '',
  time TEXT NOT NULL DEFAULT '',
  accession TEXT NOT NULL DEFAULT '',
  description TEXT NOT NULL DEFAULT '');
CREATE TABLE exams (
  id INTEGER PRIMARY KEY,
  code TEXT NOT NULL UNIQUE,
  accession TEXT NOT NULL DEFAULT '',
  patient_id TEXT NOT NULL DEFAULT '',
  patient_name TEXT NOT NULL DEFAULT '',
  study_date TEXT NOT NULL DEFAULT '',
  study_uid TEXT NOT NULL DEFAULT '',
  state TEXT NOT NULL CHECK (state IN ('registered','receiving','queued','rendering','finished','failed')),
  clinic TEXT,
  receipt_at INTEGER NOT NULL DEFAULT 0,
  receipt_patient_id TEXT NOT NULL DEFAULT '',
  receipt_patient_name TEXT NOT NULL DEFAULT '',
  receipt_received_date TEXT NOT NULL DEFAULT '',
  receipt_due_date TEXT NOT NULL DEFAULT '',
  receipt_notes TEXT NOT NULL DEFAULT '',
  created_at INTEGER NOT NULL,
  updated_at INTEGER NOT NULL);
CREATE TABLE series (
  id INTEGER PRIMARY KEY,
  study_id INTEGER NOT NULL REFERENCES studies(id),
  exam_id INTEGER REFERENCES exams(id),
  series_uid TEXT NOT NULL UNIQUE,
  modality TEXT NOT NULL DEFAULT '',
  description TEXT NOT NULL DEFAULT '',
  protocol_name TEXT NOT NULL DEFAULT '',
  body_part TEXT NOT NULL DEFAULT '',
  number INTEGER,
  state TEXT NOT NULL CHECK (state IN ('receiving','complete','failed')),
  arch TEXT CHECK (arch IN ('maxillary','mandible','both')),
  directory TEXT NOT NULL DEFAULT '',
  header_path TEXT NOT NULL DEFAULT '',
  error TEXT NOT NULL DEFAULT '',
  instance_count INTEGER NOT NULL DEFAULT 0,
  first_arrival INTEGER NOT NULL,
  last_arrival INTEGER NOT NULL);
CREATE INDEX series_by_state ON series (state, last_arrival);
CREATE INDEX series_by_exam ON series (exam_id);
CREATE TABLE instances (
  id INTEGER PRIMARY KEY,
  series_id INTEGER NOT NULL REFERENCES series(id),
  sop_uid TEXT NOT NULL UNIQUE,
  sop_class TEXT NOT NULL DEFAULT '',
  transfer_syntax TEXT NOT NULL DEFAULT '',
  path TEXT NOT NULL,
  size INTEGER NOT NULL,
  sha256 TEXT NOT NULL DEFAULT '',
  calling_ae TEXT NOT NULL DEFAULT '',
  received_at INTEGER NOT NULL);
CREATE INDEX instances_by_series ON instances (series_id);
CREATE TABLE render_jobs (
  id INTEGER PRIMARY KEY,
  exam_id INTEGER NOT NULL REFERENCES exams(id),
  batch_path TEXT NOT NULL,
  state TEXT NOT NULL CHECK (state IN ('pending','running','finished','failed')),
  attempts INTEGER NOT NULL DEFAULT 0,
  lease_owner TEXT NOT NULL DEFAULT '',
  lease_expiry INTEGER NOT NULL DEFAULT 0,
  last_error TEXT NOT NULL DEFAULT '',
  created_at INTEGER NOT NULL,
  updated_at INTEGER NOT NULL,
  started_at INTEGER NOT NULL DEFAULT 0,
  finished_at INTEGER NOT NULL DEFAULT 0);
CREATE INDEX render_jobs_by_state ON render_jobs (state, id);
CREATE TABLE clinics (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  role TEXT NOT NULL CHECK (role IN ('clinic','lab')),
  key_hash TEXT NOT NULL,
  revoked INTEGER NOT NULL DEFAULT 0,
  created_at INTEGER NOT NULL,
  revoked_at INTEGER NOT NULL DEFAULT 0);
)sql";

// v2: retry backoff, the lab's supplementary exam fields, and the indexes behind the
// query endpoint's filters and its stable order.
constexpr const char* kVersion2 = R"sql(
ALTER TABLE render_jobs ADD COLUMN not_before INTEGER NOT NULL DEFAULT 0;
CREATE TABLE exam_fields (
  exam_id INTEGER NOT NULL REFERENCES exams(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  value TEXT NOT NULL,
  PRIMARY KEY (exam_id, name));
CREATE INDEX exams_by_date ON exams (study_date DESC, code);
CREATE INDEX exams_by_clinic ON exams (clinic, study_date DESC, code);
CREATE INDEX exams_by_patient ON exams (patient_id, study_date);
CREATE INDEX exams_by_accession ON exams (accession);
CREATE INDEX exams_by_state ON exams (state, study_date DESC, code);
CREATE UNIQUE INDEX clinics_by_key ON clinics (key_hash);
CREATE INDEX render_jobs_by_exam ON render_jobs (exam_id, state);
)sql";

// v3: an instance's dataset fingerprint is XXH3-128 taken while it is received (SHA-256
// cost too much CPU per C-STORE); the old SHA-256 values stay, marked as such.
constexpr const char* kVersion3 = R"sql(
ALTER TABLE instances RENAME COLUMN sha256 TO fingerprint;
UPDATE instances SET fingerprint = 'sha256:' || fingerprint WHERE fingerprint != '';
)sql";

// v4: a finished exam that lacks outputs (a stage failed on its input) says what the lab
// must look at; so does its job. A job says why it was queued (a re-render's reason), and
// every published version of an exam is kept: when, by which job, why, and what it lacked.
constexpr const char* kVersion4 = R"sql(
ALTER TABLE exams ADD COLUMN attention TEXT NOT NULL DEFAULT '';
ALTER TABLE render_jobs ADD COLUMN attention TEXT NOT NULL DEFAULT '';
ALTER TABLE render_jobs ADD COLUMN reason TEXT NOT NULL DEFAULT '';
CREATE TABLE exam_versions (
  id INTEGER PRIMARY KEY,
  exam_id INTEGER NOT NULL REFERENCES exams(id),
  version INTEGER NOT NULL,
  job_id INTEGER NOT NULL REFERENCES render_jobs(id),
  reason TEXT NOT NULL DEFAULT '',
  attention TEXT NOT NULL DEFAULT '',
  published_at INTEGER NOT NULL,
  UNIQUE (exam_id, version));
)sql";

// v5: several SCP nodes on one index. A node claims a stable series before completing it
// (claim_owner until claim_until), so a series received over two nodes completes once;
// a job says what it renders (render_key), so the same exam state is queued once.
constexpr const char* kVersion5 = R"sql(
ALTER TABLE series ADD COLUMN claim_owner TEXT NOT NULL DEFAULT '';
ALTER TABLE series ADD COLUMN claim_until INTEGER NOT NULL DEFAULT 0;
ALTER TABLE render_jobs ADD COLUMN render_key TEXT NOT NULL DEFAULT '';
)sql";

// v6: the query endpoint held at 10^5 exams. A clinic's exams in one state (finished ones,
// most of the index) and a clinic's patient were found through exams_by_state and
// exams_by_clinic, visiting every exam of that state or of the clinic; these are ranges of
// the clinic's own rows, in the endpoint's order (study date descending, code).
constexpr const char* kVersion6 = R"sql(
CREATE INDEX exams_by_clinic_state ON exams (clinic, state, study_date DESC, code);
CREATE INDEX exams_by_clinic_patient ON exams (clinic, patient_id, study_date DESC, code);
)sql";

const std::vector<const char*>& steps() {
  static const std::vector<const char*> all = {kVersion1, kVersion2, kVersion3, kVersion4, kVersion5, kVersion6};
  return all;
}

}  // namespace

int latestSchemaVersion() { return static_cast<int>(steps().size()); }

int readSchemaVersion(SqliteConnection& db) {
  Statement hasVersion = db.prepare("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'schema_version'");
  hasVersion.step();
  if (hasVersion.int64(0) == 0) {
    Statement tables = db.prepare("SELECT count(*) FROM sqlite_master WHERE type = 'table'");
    tables.step();
    if (tables.int64(0) != 0) throwBadInput(db.path().string(), "a database without schema_version: not a DIVITOR index");
    return 0;
  }
  Statement version = db.prepare("SELECT version FROM schema_version");
  if (!version.step()) throwBadInput(db.path().string(), "schema_version is empty");
  return version.int32(0);
}

void migrateSchema(SqliteConnection& db, int target) {
  // An index with data is copied before its first step up (index.sqlite.vN.bak beside it):
  // a failed or regretted upgrade can go back. Read outside a transaction (VACUUM cannot
  // run in one); two processes racing here both find the copy made or make it once.
  if (const int before = readSchemaVersion(db); before > 0 && before < target && db.path() != ":memory:") {
    const std::filesystem::path copy = db.path().string() + ".v" + std::to_string(before) + ".bak";
    if (!std::filesystem::exists(copy)) {
      try {
        backupSqliteIndex(db, copy);
      } catch (const Error&) {
        if (!std::filesystem::exists(copy)) throw;  // the other process made it meanwhile otherwise
      }
    }
  }
  // Each step reads the version under the write lock: two processes opening a fresh
  // index at once must not both apply step 1.
  while (true) {
    Transaction tx(db);
    const int current = readSchemaVersion(db);
    if (current > latestSchemaVersion())
      throwBadInput(db.path().string(), "index schema version " + std::to_string(current) +
                                            " is newer than this build knows (" +
                                            std::to_string(latestSchemaVersion()) + ")");
    if (current >= target) return;
    if (current == 0) db.execute(kApplicationId);
    db.execute(steps()[static_cast<std::size_t>(current)]);
    db.prepare("UPDATE schema_version SET version = ?").bind(1, current + 1).run();
    tx.commit();
  }
}

}  // namespace divitor::archive
