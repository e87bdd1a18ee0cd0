#pragma once
// A thin RAII layer over one libpq connection: statements prepared once per SQL text and
// cached, values only ever sent as parameters (text format), transactions rolled back
// unless committed, LISTEN/NOTIFY. Not thread-safe: PgIndex serialises access.
// Errors name the database as "postgresql DB on HOST" (never the password).
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

struct pg_conn;
struct pg_result;

namespace divitor::archive {

// How to reach the database: a libpq connection string or URI
// ("postgresql:///divitor?host=/run/postgresql", "host=db1 dbname=divitor user=lab"), and
// optionally a file whose first line is the password. Without a file libpq's own sources
// apply (PGPASSWORD, ~/.pgpass).
struct PgSettings {
  std::string connection;
  std::filesystem::path passwordFile;
};

// The password file's first line; Io when unreadable, BadInput when empty.
std::string readPasswordFile(const std::filesystem::path& file);
// "postgresql DB on HOST:PORT" from a connection string, for messages and logs.
std::string describeConnection(const std::string& connection);

// Parameters of one statement, $1, $2, ... in the order added.
class PgParams {
 public:
  PgParams& add(std::int64_t v) { values_.push_back(std::to_string(v)); return *this; }
  PgParams& add(int v) { return add(static_cast<std::int64_t>(v)); }
  PgParams& add(const std::string& v) { values_.push_back(v); return *this; }
  PgParams& add(const char* v) { values_.push_back(std::string(v)); return *this; }
  PgParams& add(std::nullopt_t) { values_.push_back(std::nullopt); return *this; }
  template <typename T>
  PgParams& add(const std::optional<T>& v) { return v ? add(*v) : add(std::nullopt); }
  const std::vector<std::optional<std::string>>& values() const { return values_; }

 private:
  std::vector<std::optional<std::string>> values_;
};

template <typename... T>
PgParams params(const T&... values) {
  PgParams p;
  (p.add(values), ...);
  return p;
}

// One statement's result (rows in text format); owns the PGresult.
class PgResult {
 public:
  explicit PgResult(pg_result* result) : result_(result) {}
  ~PgResult();
  PgResult(PgResult&& other) noexcept : result_(other.result_) { other.result_ = nullptr; }
  PgResult& operator=(PgResult&&) = delete;
  PgResult(const PgResult&) = delete;

  int rows() const;
  int affected() const;  // rows changed by INSERT/UPDATE/DELETE
  bool isNull(int row, int column) const;
  std::string text(int row, int column) const;
  std::int64_t int64(int row, int column) const;  // Internal when the value is not an integer
  int int32(int row, int column) const { return static_cast<int>(int64(row, column)); }
  std::optional<std::int64_t> optionalInt64(int row, int column) const;
  std::optional<std::string> optionalText(int row, int column) const;
  pg_result* raw() const { return result_; }

 private:
  pg_result* result_;
};

// One row of a result, with the column accessors the shared row readers use (index_rows.h).
struct PgRow {
  const PgResult& result;
  int row;
  std::int64_t int64(int c) const { return result.int64(row, c); }
  int int32(int c) const { return result.int32(row, c); }
  std::string text(int c) const { return result.text(row, c); }
  std::optional<std::int64_t> optionalInt64(int c) const { return result.optionalInt64(row, c); }
  std::optional<std::string> optionalText(int c) const { return result.optionalText(row, c); }
};

class PgConnection {
 public:
  // Connects; Io naming the database when it cannot (wrong host, refused password, ...).
  explicit PgConnection(const PgSettings& settings);
  ~PgConnection();
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;

  // A statement with parameters, prepared once per SQL text on this connection.
  PgResult exec(const std::string& sql, const PgParams& params = {});
  // Fixed SQL without values (DDL, several statements at once).
  void execute(const std::string& sql);

  // LISTEN on a channel (a fixed identifier, not a value).
  void listen(const std::string& channel);
  // Waits up to timeout for a notification on a channel listened to; true when one (or
  // more) arrived. Reads the connection's socket; Io when the connection is lost.
  bool waitForNotification(std::chrono::milliseconds timeout);

  // Used by PgTransaction. A connection lost inside a transaction is not re-established
  // for the rest of it: its statements fail instead of running outside the transaction.
  void begin();
  std::string commit();  // the command tag the server answered ("COMMIT" or "ROLLBACK")
  void rollback();

  const std::string& description() const { return description_; }
  [[noreturn]] void fail(const std::string& what) const;

 private:
  void reconnectIfLost();
  PgResult checked(pg_result* raw, const std::string& sql) const;  // Io naming SQLSTATE unless ok
  std::string connectionString_;
  std::string password_;
  std::string description_;
  pg_conn* conn_ = nullptr;
  std::map<std::string, std::string> prepared_;  // SQL -> statement name
  std::vector<std::string> channels_;
  bool transaction_ = false;
};

// BEGIN ... COMMIT, rolled back unless commit() is called.
class PgTransaction {
 public:
  explicit PgTransaction(PgConnection& db);
  ~PgTransaction();
  PgTransaction(const PgTransaction&) = delete;
  PgTransaction& operator=(const PgTransaction&) = delete;
  void commit();

 private:
  PgConnection& db_;
  bool open_ = true;
};

}  // namespace divitor::archive
