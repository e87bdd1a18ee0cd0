#include "core/archive/pg_connection.h"

#include <libpq-fe.h>
#include <poll.h>

#include <cerrno>
#include <charconv>
#include <fstream>

#include "core/error/error.h"

namespace divitor::archive {

namespace {

std::string trimmedMessage(const char* message) {
  std::string m = message ? message : "";
  while (!m.empty() && (m.back() == '\n' || m.back() == ' ')) m.pop_back();
  return m;
}

void ignoreNotice(void*, const char*) {}  // "already exists, skipping" and the like

}  // namespace

std::string readPasswordFile(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throwIo(file.string(), "cannot read the database password file");
  std::string line;
  std::getline(in, line);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  if (line.empty()) throwBadInput(file.string(), "the database password file's first line is empty");
  return line;
}

std::string describeConnection(const std::string& connection) {
  char* err = nullptr;
  PQconninfoOption* options = PQconninfoParse(connection.c_str(), &err);
  if (!options) {
    PQfreemem(err);
    return "postgresql (unparsable connection string)";
  }
  std::string db, host, port;
  for (PQconninfoOption* o = options; o->keyword; ++o) {
    if (!o->val) continue;
    const std::string k = o->keyword;
    if (k == "dbname") db = o->val;
    if (k == "host") host = o->val;
    if (k == "port") port = o->val;
  }
  PQconninfoFree(options);
  std::string d = "postgresql " + (db.empty() ? std::string("(default database)") : db);
  d += " on " + (host.empty() ? std::string("(default socket)") : host);
  if (!port.empty()) d += ":" + port;
  return d;
}

// ---------------------------------------------------------------- PgResult

PgResult::~PgResult() {
  if (result_) PQclear(result_);
}

int PgResult::rows() const { return PQntuples(result_); }

int PgResult::affected() const {
  const char* n = PQcmdTuples(result_);
  return n && *n ? std::atoi(n) : 0;
}

bool PgResult::isNull(int row, int column) const { return PQgetisnull(result_, row, column) != 0; }

std::string PgResult::text(int row, int column) const {
  if (isNull(row, column)) return "";
  return std::string(PQgetvalue(result_, row, column), static_cast<std::size_t>(PQgetlength(result_, row, column)));
}

std::int64_t PgResult::int64(int row, int column) const {
  if (isNull(row, column)) return 0;
  const char* v = PQgetvalue(result_, row, column);
  const char* end = v + PQgetlength(result_, row, column);
  std::int64_t out = 0;
  const auto [p, ec] = std::from_chars(v, end, out);
  if (ec != std::errc() || p != end)
    throw Error(ErrorKind::Internal, "postgresql column " + std::string(PQfname(result_, column)),
                "not an integer: " + std::string(v, end));
  return out;
}

std::optional<std::int64_t> PgResult::optionalInt64(int row, int column) const {
  if (isNull(row, column)) return std::nullopt;
  return int64(row, column);
}

std::optional<std::string> PgResult::optionalText(int row, int column) const {
  if (isNull(row, column)) return std::nullopt;
  return text(row, column);
}

// ---------------------------------------------------------------- PgConnection

PgConnection::PgConnection(const PgSettings& settings)
    : connectionString_(settings.connection), description_(describeConnection(settings.connection)) {
  if (!settings.passwordFile.empty()) password_ = readPasswordFile(settings.passwordFile);
  // Later keywords override earlier ones: the string's own connect_timeout wins over ours,
  // the password file over a password in the string.
  std::vector<const char*> keys = {"connect_timeout", "dbname", "client_encoding"};
  std::vector<const char*> values = {"10", connectionString_.c_str(), "UTF8"};
  if (!password_.empty()) {
    keys.push_back("password");
    values.push_back(password_.c_str());
  }
  keys.push_back(nullptr);
  values.push_back(nullptr);
  conn_ = PQconnectdbParams(keys.data(), values.data(), /*expand_dbname=*/1);
  if (!conn_) throwIo(description_, "out of memory for a connection");
  if (PQstatus(conn_) != CONNECTION_OK) {
    const std::string message = trimmedMessage(PQerrorMessage(conn_));
    PQfinish(conn_);
    conn_ = nullptr;
    errno = 0;
    throwIo(description_, "cannot connect: " + message);
  }
  PQsetNoticeProcessor(conn_, ignoreNotice, nullptr);
}

PgConnection::~PgConnection() {
  if (conn_) PQfinish(conn_);
}

void PgConnection::begin() {
  reconnectIfLost();
  checked(PQexec(conn_, "BEGIN"), "BEGIN");
  transaction_ = true;
}

void PgConnection::rollback() {
  transaction_ = false;
  if (PQstatus(conn_) == CONNECTION_OK) checked(PQexec(conn_, "ROLLBACK"), "ROLLBACK");
}

void PgConnection::fail(const std::string& what) const {
  errno = 0;
  throwIo(description_, what + ": " + trimmedMessage(PQerrorMessage(conn_)));
}

// A server restart or a dropped network leaves the connection bad: outside a transaction
// nothing is lost by connecting again (statements are prepared again, channels listened).
void PgConnection::reconnectIfLost() {
  if (PQstatus(conn_) == CONNECTION_OK) return;
  PQreset(conn_);
  if (PQstatus(conn_) != CONNECTION_OK) fail("connection lost and not re-established");
  prepared_.clear();
  const std::vector<std::string> channels = std::move(channels_);
  channels_.clear();
  for (const std::string& c : channels) listen(c);
}

PgResult PgConnection::exec(const std::string& sql, const PgParams& params) {
  // PostgreSQL text cannot hold a NUL byte (libpq would cut the value there): refused
  // rather than stored shortened.
  for (std::size_t i = 0; i < params.values().size(); ++i)
    if (const auto& v = params.values()[i]; v && v->find('\0') != std::string::npos)
      throwBadInput(description_, "value $" + std::to_string(i + 1) + " holds a NUL byte, which PostgreSQL text cannot store");
  if (!transaction_) reconnectIfLost();
  auto it = prepared_.find(sql);
  if (it == prepared_.end()) {
    const std::string name = "divitor_" + std::to_string(prepared_.size() + 1);
    checked(PQprepare(conn_, name.c_str(), sql.c_str(), 0, nullptr), sql);
    it = prepared_.emplace(sql, name).first;
  }
  std::vector<const char*> values;
  values.reserve(params.values().size());
  for (const auto& v : params.values()) values.push_back(v ? v->c_str() : nullptr);
  return checked(PQexecPrepared(conn_, it->second.c_str(), static_cast<int>(values.size()), values.data(), nullptr,
                                nullptr, 0),
                 sql);
}

std::string PgConnection::commit() {
  transaction_ = false;
  PgResult r = checked(PQexec(conn_, "COMMIT"), "COMMIT");
  return PQcmdStatus(r.raw());
}

void PgConnection::execute(const std::string& sql) {
  if (!transaction_) reconnectIfLost();
  checked(PQexec(conn_, sql.c_str()), sql);
}

PgResult PgConnection::checked(pg_result* raw, const std::string& sql) const {
  if (!raw) fail("no result for " + sql);
  PgResult result(raw);
  const ExecStatusType status = PQresultStatus(raw);
  if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK) return result;
  const char* state = PQresultErrorField(raw, PG_DIAG_SQLSTATE);
  errno = 0;
  throwIo(description_, "statement failed (SQLSTATE " + std::string(state ? state : "?") +
                            "): " + trimmedMessage(PQresultErrorMessage(raw)) + " in: " + sql.substr(0, 200));
}

void PgConnection::listen(const std::string& channel) {
  execute("LISTEN " + channel);
  channels_.push_back(channel);
}

bool PgConnection::waitForNotification(std::chrono::milliseconds timeout) {
  auto drain = [&] {
    bool any = false;
    while (PGnotify* n = PQnotifies(conn_)) {
      any = true;
      PQfreemem(n);
    }
    return any;
  };
  reconnectIfLost();
  if (PQconsumeInput(conn_) == 0) fail("reading notifications");
  if (drain()) return true;
  pollfd fd{PQsocket(conn_), POLLIN, 0};
  if (fd.fd < 0) fail("no socket to wait on");
  const int ready = ::poll(&fd, 1, static_cast<int>(timeout.count()));
  if (ready < 0 && errno != EINTR) throwIo(description_, "waiting for notifications");
  if (ready <= 0) return false;
  if (PQconsumeInput(conn_) == 0) fail("reading notifications");
  return drain();
}

// ---------------------------------------------------------------- PgTransaction

PgTransaction::PgTransaction(PgConnection& db) : db_(db) { db_.begin(); }

PgTransaction::~PgTransaction() {
  if (!open_) return;
  try {
    db_.rollback();
  } catch (...) {
    // The connection is gone: the server rolls the transaction back itself.
  }
}

void PgTransaction::commit() {
  open_ = false;
  // A transaction that failed earlier answers COMMIT with ROLLBACK, not an error.
  if (db_.commit() != "COMMIT") throwIo(db_.description(), "the transaction was rolled back instead of committed");
}

}  // namespace divitor::archive
