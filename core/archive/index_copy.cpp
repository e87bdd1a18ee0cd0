#include "core/archive/index_copy.h"

#include <optional>

#include "core/archive/archive_index.h"
#include "core/archive/pg_schema.h"
#include "core/archive/sha256.h"
#include "core/archive/sqlite_connection.h"
#include "core/archive/sqlite_index.h"
#include "core/archive/sqlite_schema.h"
#include "core/error/error.h"

namespace divitor::archive {

namespace {

struct Table {
  const char* name;
  const char* order;  // the key order in which both sides are read and hashed
  bool serialId;      // an id column whose sequence must continue after the copied rows
};

// Parents before children (foreign keys).
const Table kTables[] = {
    {"patients", "id", true},        {"studies", "id", true},          {"exams", "id", true},
    {"series", "id", true},          {"instances", "id", true},        {"render_jobs", "id", true},
    {"exam_fields", "exam_id, name", false}, {"exam_versions", "id", true}, {"clinics", "id", true},
};

std::vector<std::string> columnsOf(SqliteConnection& db, const char* table) {
  std::vector<std::string> columns;
  Statement q = db.prepare(std::string("SELECT name FROM pragma_table_info('") + table + "') ORDER BY cid");
  while (q.step()) columns.push_back(q.text(0));
  if (columns.empty()) throwBadInput(db.path().string(), std::string("no table ") + table);
  return columns;
}

std::string joined(const std::vector<std::string>& columns) {
  std::string out;
  for (const std::string& c : columns) out += (out.empty() ? "" : ", ") + c;
  return out;
}

// One row into the hash: each value with its length (NULL distinct from ''), so that no
// two different rows hash alike.
void hashRow(Sha256& h, const std::vector<std::optional<std::string>>& row) {
  for (const auto& v : row) {
    const std::string field = v ? std::to_string(v->size()) + ":" + *v : "N";
    h.update(field);
    h.update(";");
  }
  h.update("\n");
}

}  // namespace

CopyReport copySqliteToPostgresql(const std::filesystem::path& sqliteFile, const PgSettings& target, bool dryRun) {
  if (!std::filesystem::is_regular_file(sqliteFile)) throwBadInput(sqliteFile.string(), "no SQLite index here");
  CopyReport report;
  report.dryRun = dryRun;
  {
    SqliteConnection probe(sqliteFile, 10000);
    report.sourceVersion = readSchemaVersion(probe);
  }
  if (report.sourceVersion < 1) throwBadInput(sqliteFile.string(), "an empty database, not a DIVITOR index");
  if (report.sourceVersion > kSchemaVersion)
    throwBadInput(sqliteFile.string(), "index schema version " + std::to_string(report.sourceVersion) +
                                           " is newer than this build knows (" + std::to_string(kSchemaVersion) + ")");
  if (!dryRun && report.sourceVersion < kSchemaVersion) {
    SqliteIndex upgrade(sqliteFile);  // the source's own migrations first
  }
  if (dryRun && report.sourceVersion < kSchemaVersion)
    throwBadInput(sqliteFile.string(), "schema version " + std::to_string(report.sourceVersion) +
                                           ": open it once with this build (or migrate without --dry-run) first");

  SqliteConnection source(sqliteFile, 10000);
  PgConnection pg(target);
  if (!dryRun) migratePgSchema(pg, kSchemaVersion);
  const int targetVersion = readPgSchemaVersion(pg);
  if (targetVersion != 0 && targetVersion != kSchemaVersion)
    throwBadInput(pg.description(), "target schema version " + std::to_string(targetVersion) + ", expected " +
                                        std::to_string(kSchemaVersion) + " or an empty database");

  PgTransaction tx(pg);
  Transaction read(source, false);  // one snapshot of the source
  for (const Table& t : kTables) {
    if (targetVersion != 0 || !dryRun) {
      const std::int64_t present = pg.exec(std::string("SELECT count(*) FROM ") + t.name).int64(0, 0);
      if (present != 0)
        throwBadInput(pg.description(), std::to_string(present) + " row(s) already in " + t.name +
                                            ": the target must be an empty index");
    }
    const std::vector<std::string> columns = columnsOf(source, t.name);
    const std::string list = joined(columns);
    std::string insert = std::string("INSERT INTO ") + t.name + " (" + list + ") VALUES (";
    for (std::size_t i = 0; i < columns.size(); ++i) insert += (i ? ", $" : "$") + std::to_string(i + 1);
    insert += ")";

    TableCopy copy;
    copy.table = t.name;
    Sha256 sourceHash;
    Statement q = source.prepare("SELECT " + list + " FROM " + t.name + " ORDER BY " + t.order);
    while (q.step()) {
      std::vector<std::optional<std::string>> row;
      PgParams values;
      for (std::size_t c = 0; c < columns.size(); ++c) {
        const auto v = q.optionalText(static_cast<int>(c));
        row.push_back(v);
        values.add(v);
      }
      hashRow(sourceHash, row);
      if (!dryRun) pg.exec(insert, values);
      ++copy.rows;
    }
    copy.sourceHash = sourceHash.hexDigest();

    if (!dryRun) {
      if (t.serialId && copy.rows > 0)
        pg.exec(std::string("SELECT setval(pg_get_serial_sequence('") + t.name + "', 'id'), (SELECT max(id) FROM " +
                t.name + "))");
      PgResult back = pg.exec("SELECT " + list + " FROM " + t.name + " ORDER BY " + t.order);
      Sha256 targetHash;
      for (int r = 0; r < back.rows(); ++r) {
        std::vector<std::optional<std::string>> row;
        for (std::size_t c = 0; c < columns.size(); ++c) row.push_back(back.optionalText(r, static_cast<int>(c)));
        hashRow(targetHash, row);
      }
      copy.targetHash = targetHash.hexDigest();
      if (back.rows() != copy.rows || copy.targetHash != copy.sourceHash)
        throwBadInput(pg.description(), std::string("table ") + t.name + ": " + std::to_string(back.rows()) +
                                            " row(s) read back of " + std::to_string(copy.rows) +
                                            ", content hash differs: nothing was copied");
    }
    report.tables.push_back(copy);
  }
  read.commit();
  if (!dryRun) tx.commit();
  return report;
}

}  // namespace divitor::archive
